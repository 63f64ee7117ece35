// dem2d CONFIG.ini [--section.key=value ...]: see README.md and `dem2d --help`.
#include "run.hpp"

int main(int argc, char** argv) { return dem2d::run_program(argc, argv); }
