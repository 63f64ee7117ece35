// PNG figures of the ballast study (studies/ballast_study.cpp), drawn with gnuplot through
// gnuplot-iostream. The functions only read CSV files the study wrote; they compute no physics
// (only drawing geometry: line widths from forces, rose wedges from bin counts).
#pragma once

#include <string>
#include <vector>

namespace dem2d::plots {

struct BallastBox {
  double xmin = 0.0, xmax = 1.0, ymin = 0.0, ymax = 1.0;
};

// Panels of body outlines (CSV body,kind,x,y; kind floor / stone / disc / sleeper), one per file.
void plot_ballast_beds(const std::vector<std::string>& outline_csvs, const std::vector<std::string>& titles,
                       const BallastBox& box, const std::string& png_path);

// Panels of outlines with force chains over them (CSV x1,y1,x2,y2,normal_force_n): lines whose width
// is proportional to the normal force (the largest of each panel drawn 8 px wide).
void plot_force_chains(const std::vector<std::string>& outline_csvs,
                       const std::vector<std::string>& chain_csvs, const std::vector<std::string>& titles,
                       const BallastBox& box, const std::string& png_path);

// Settlement (mm) against load (kN/m) from the monotonic CSVs (columns load_n_m, settlement_m).
void plot_settlement_load(const std::vector<std::string>& csvs, const std::vector<std::string>& labels,
                          const std::string& png_path);

// Permanent settlement (mm) against cycle number on a log axis (cycles.csv).
void plot_permanent_settlement(const std::vector<std::string>& csvs, const std::vector<std::string>& labels,
                               const std::string& png_path);

// Energy ledger per cycle (cycles.csv): work by the load, damping and slip dissipation, change of
// stored energy, and the closure (right panel, log scale of |closure| / turnover).
void plot_energy_cycles(const std::vector<std::string>& csvs, const std::vector<std::string>& labels,
                        const std::string& png_path);

// Rose diagrams of contact-normal counts (fabric.csv: bin_start_deg and one column per panel, 10-degree
// bins over [0, 180); each bin drawn with its opposite), one panel per column.
void plot_fabric_roses(const std::string& fabric_csv, const std::vector<std::string>& titles,
                       const std::string& png_path);

// Target grading curve and the samples' mass passing (grading.csv), log sieve axis.
void plot_grading(const std::string& grading_csv, const std::string& png_path);

}  // namespace dem2d::plots
