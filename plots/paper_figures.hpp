// PNG figures of the paper study (Kim et al., KRRI, Figs 3 and 4), drawn with gnuplot through
// gnuplot-iostream. The functions only read CSV files a study wrote; they compute no physics.
#pragma once

#include <string>
#include <vector>

namespace dem2d::plots {

struct Box {
  double xmin = 0.0, xmax = 1.0, ymin = 0.0, ymax = 1.0;
};

// Figure 3: panels side by side, each the discs of one CSV file with columns x,y,radius,overlap_ratio
// (header line first) drawn to scale as circles coloured by overlap / radius; the domain as a frame.
void plot_disc_snapshots(const std::vector<std::string>& csv_paths, const std::vector<std::string>& titles,
                         const Box& domain, double colour_max, const std::string& png_path);

// Figure 4: two panels on a log y-axis, (a) column 2 and (b) column 3 of each CSV file
// (step,unbalanced_force_ratio,speed_ratio), one curve per file.
void plot_decay_curves(const std::vector<std::string>& csv_paths, const std::vector<std::string>& labels,
                       const std::string& png_path);

// "pngcairo" when this gnuplot has it, else "png".
std::string png_terminal();

}  // namespace dem2d::plots
