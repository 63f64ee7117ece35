#include "ballast_figures.hpp"

#include <gnuplot-iostream.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "gnuplot_text.hpp"
#include "paper_figures.hpp"

namespace dem2d::plots {

namespace {

struct Outline {
  std::string kind;
  std::vector<std::pair<double, double>> points;
};

std::vector<Outline> read_outlines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::map<long, Outline> bodies;
  std::vector<long> order;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream s(line);
    std::string body, kind, x, y;
    std::getline(s, body, ',');
    std::getline(s, kind, ',');
    std::getline(s, x, ',');
    std::getline(s, y, ',');
    const long id = std::stol(body);
    if (!bodies.count(id)) order.push_back(id);
    Outline& o = bodies[id];
    o.kind = kind;
    o.points.push_back({std::stod(x), std::stod(y)});
  }
  std::vector<Outline> out;
  for (long id : order) out.push_back(bodies[id]);
  return out;
}

std::vector<std::vector<double>> read_numbers(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

void draw_outlines(Gnuplot& gp, const std::vector<Outline>& outlines) {
  int id = 1;
  for (const Outline& o : outlines) {
    if (o.points.size() < 3) continue;
    gp << "set object " << id++ << " polygon from ";
    for (std::size_t i = 0; i <= o.points.size(); ++i) {
      const auto& p = o.points[i % o.points.size()];
      gp << (i ? " to " : "") << p.first << "," << p.second;
    }
    const char* colour = o.kind == "floor" ? "#555555" : (o.kind == "sleeper" ? "#9e9e9e" : "#d9c7a3");
    gp << " back fc rgb '" << colour << "' fillstyle solid 0.9 border lc rgb '#303030' lw 0.5\n";
  }
}

void frame(Gnuplot& gp, const BallastBox& box) {
  gp << "set size ratio -1\nunset key\n";
  gp << "set xrange [" << box.xmin << ":" << box.xmax << "]\nset yrange [" << box.ymin << ":" << box.ymax
     << "]\n";
  gp << "set xlabel 'x (m)'\nset ylabel 'y (m)'\n";
}

const char* kColours[] = {"#d95f02", "#1b9e77", "#7570b3", "#e7298a"};

// Clips the segment (x1, y1, x2, y2) to the box (gnuplot does not clip arrows), Liang-Barsky; false when
// nothing of it is inside. A chain across a periodic side leaves the frame this way.
bool clip_to_box(double* seg, const BallastBox& box) {
  const double dx = seg[2] - seg[0], dy = seg[3] - seg[1];
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {seg[0] - box.xmin, box.xmax - seg[0], seg[1] - box.ymin, box.ymax - seg[1]};
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
  }
  if (t0 > t1) return false;
  const double x0 = seg[0], y0 = seg[1];
  seg[0] = x0 + t0 * dx;
  seg[1] = y0 + t0 * dy;
  seg[2] = x0 + t1 * dx;
  seg[3] = y0 + t1 * dy;
  return true;
}

}  // namespace

void plot_ballast_beds(const std::vector<std::string>& outline_csvs, const std::vector<std::string>& titles,
                       const BallastBox& box, const std::string& png_path) {
  if (outline_csvs.empty() || outline_csvs.size() != titles.size())
    throw std::invalid_argument("plot_ballast_beds: bad inputs");
  const double aspect = (box.ymax - box.ymin) / (box.xmax - box.xmin);
  const int w = 520;
  const int h = static_cast<int>(w * aspect) + 90;
  Gnuplot gp("gnuplot");
  gp << "set terminal " << png_terminal() << " size " << w * static_cast<int>(outline_csvs.size()) << "," << h
     << " font 'Sans,10'\n";
  gp << "set output " << quoted(png_path) << "\n";
  gp << "set multiplot layout 1," << outline_csvs.size() << "\n";
  for (std::size_t i = 0; i < outline_csvs.size(); ++i) {
    gp << "unset object\n";
    frame(gp, box);
    draw_outlines(gp, read_outlines(outline_csvs[i]));
    gp << "set title " << quoted(titles[i]) << "\nplot 1/0 notitle\n";
  }
  gp << "unset multiplot\nset output\n";
}

void plot_force_chains(const std::vector<std::string>& outline_csvs,
                       const std::vector<std::string>& chain_csvs, const std::vector<std::string>& titles,
                       const BallastBox& box, const std::string& png_path) {
  if (outline_csvs.size() != chain_csvs.size() || outline_csvs.size() != titles.size() || titles.empty())
    throw std::invalid_argument("plot_force_chains: bad inputs");
  const double aspect = (box.ymax - box.ymin) / (box.xmax - box.xmin);
  const int w = 720;
  const int h = static_cast<int>(w * aspect) + 90;
  Gnuplot gp("gnuplot");
  gp << "set terminal " << png_terminal() << " size " << w * static_cast<int>(titles.size()) << "," << h
     << " font 'Sans,10'\n";
  gp << "set output " << quoted(png_path) << "\n";
  gp << "set multiplot layout 1," << titles.size() << "\n";
  for (std::size_t i = 0; i < titles.size(); ++i) {
    gp << "unset object\nunset arrow\n";
    frame(gp, box);
    draw_outlines(gp, read_outlines(outline_csvs[i]));
    const auto chains = read_numbers(chain_csvs[i]);
    double fmax = 0.0;
    for (const auto& c : chains) fmax = std::max(fmax, c.at(4));
    int id = 1;
    for (const auto& c : chains) {
      const double lw = 8.0 * c[4] / fmax;
      if (lw < 0.15) continue;
      double seg[4] = {c[0], c[1], c[2], c[3]};
      if (!clip_to_box(seg, box)) continue;
      gp << "set arrow " << id++ << " from " << seg[0] << "," << seg[1] << " to " << seg[2] << "," << seg[3]
         << " nohead front lw " << lw << " lc rgb '#b2182b'\n";
    }
    gp << "set title "
       << quoted(titles[i] + " (max " + std::to_string(static_cast<int>(std::lround(fmax))) +
                 " N/m per contact = 8 px)")
       << "\nplot 1/0 notitle\n";
  }
  gp << "unset multiplot\nset output\n";
}

void plot_settlement_load(const std::vector<std::string>& csvs, const std::vector<std::string>& labels,
                          const std::string& png_path) {
  Gnuplot gp("gnuplot");
  gp << "set terminal " << png_terminal() << " size 800,560 font 'Sans,11'\n";
  gp << "set output " << quoted(png_path) << "\nset datafile separator ','\nset grid\nset key top left\n";
  gp << "set xlabel 'load on the sleeper (kN per m)'\nset ylabel 'settlement (mm)'\n";
  gp << "set title 'Monotonic loading: sleeper settlement against load'\nplot ";
  for (std::size_t i = 0; i < csvs.size(); ++i)
    gp << (i ? ", " : "") << quoted(csvs[i])
       << " every ::1 using ($2/1000):($3*1000) with lines lw 2 lc rgb '" << kColours[i % 4] << "' title "
       << quoted(labels[i]);
  gp << "\nset output\n";
}

void plot_permanent_settlement(const std::vector<std::string>& csvs, const std::vector<std::string>& labels,
                               const std::string& png_path) {
  Gnuplot gp("gnuplot");
  gp << "set terminal " << png_terminal() << " size 800,560 font 'Sans,11'\n";
  gp << "set output " << quoted(png_path) << "\nset datafile separator ','\nset grid\nset key top left\n";
  gp << "set logscale x\nset xlabel 'cycle number N'\nset ylabel 'permanent settlement (mm)'\n";
  gp << "set title 'Cyclic loading: permanent settlement at the load minimum'\nplot ";
  for (std::size_t i = 0; i < csvs.size(); ++i)
    gp << (i ? ", " : "") << quoted(csvs[i])
       << " every ::1 using 1:($2*1000) with linespoints lw 2 pt 7 ps 0.7 lc rgb '" << kColours[i % 4]
       << "' title " << quoted(labels[i]);
  gp << "\nset output\n";
}

void plot_energy_cycles(const std::vector<std::string>& csvs, const std::vector<std::string>& labels,
                        const std::string& png_path) {
  Gnuplot gp("gnuplot");
  gp << "set terminal " << png_terminal() << " size 1300,540 font 'Sans,11'\n";
  gp << "set output " << quoted(png_path) << "\nset datafile separator ','\nset grid\n";
  gp << "set multiplot layout 1,2\nset logscale x\nset xlabel 'cycle number N'\n";
  gp << "set title '(a) energy per cycle (solid: " << labels.at(0)
     << ", dashed: " << (labels.size() > 1 ? labels[1] : "")
     << ")'\nset ylabel 'J per m per cycle'\nset key top right\nplot ";
  const char* names[] = {"work by the load", "damping", "slip", "change of stored E_k+E_p+E_s"};
  const int cols[] = {3, 4, 5, 6};
  for (std::size_t i = 0; i < csvs.size(); ++i)
    for (int k = 0; k < 4; ++k)
      gp << ((i || k) ? ", " : "") << quoted(csvs[i]) << " every ::1 using 1:" << cols[k]
         << " with linespoints lw 2 pt 7 ps 0.5 dt " << (i ? 2 : 1) << " lc rgb '" << kColours[k]
         << "' title " << quoted(i == 0 ? names[k] : "");
  gp << "\nset title '(b) ledger closure per cycle'\nset logscale y\nset format y '10^{%L}'\n"
     << "set ylabel '|W - D_d - D_s - dE| / turnover'\nplot ";
  for (std::size_t i = 0; i < csvs.size(); ++i)
    gp << (i ? ", " : "") << quoted(csvs[i])
       << " every ::1 using 1:(abs($7)/$8) with linespoints lw 2 pt 7 ps 0.6 lc rgb '" << kColours[i % 4]
       << "' title " << quoted(labels[i]);
  gp << ", 1e-3 with lines dt 3 lc rgb 'black' title 'tolerance 1e-3'\nunset multiplot\nset output\n";
}

void plot_fabric_roses(const std::string& fabric_csv, const std::vector<std::string>& titles,
                       const std::string& png_path) {
  const auto rows = read_numbers(fabric_csv);
  if (rows.empty() || rows[0].size() < titles.size() + 1)
    throw std::invalid_argument("plot_fabric_roses: bad inputs");
  const double pi = 3.14159265358979323846;
  Gnuplot gp("gnuplot");
  gp << "set terminal " << png_terminal() << " size " << 380 * static_cast<int>(titles.size())
     << ",420 font 'Sans,10'\n";
  gp << "set output " << quoted(png_path) << "\nset multiplot layout 1," << titles.size() << "\n";
  for (std::size_t p = 0; p < titles.size(); ++p) {
    double total = 0.0, peak = 0.0;
    for (const auto& r : rows) {
      total += r[p + 1];
      peak = std::max(peak, r[p + 1]);
    }
    gp << "unset object\nset size ratio -1\nunset key\nunset xtics\nunset ytics\nunset border\n";
    gp << "set xrange [-1.1:1.1]\nset yrange [-1.1:1.1]\n";
    int id = 1;
    for (const auto& r : rows)
      for (int side = 0; side < 2; ++side) {
        const double a0 = (r[0] + 180.0 * side) * pi / 180.0, a1 = a0 + 10.0 * pi / 180.0;
        const double len = peak > 0.0 ? r[p + 1] / peak : 0.0;
        gp << "set object " << id++ << " polygon from 0,0 to " << len * std::cos(a0) << ","
           << len * std::sin(a0) << " to " << len * std::cos(a1) << "," << len * std::sin(a1)
           << " to 0,0 fc rgb '#4575b4' fillstyle solid 0.7 border lc rgb '#203060'\n";
      }
    gp << "set object " << id++
       << " circle at 0,0 size 1 fc rgb '#999999' fillstyle empty border lc rgb '#999999'\n";
    gp << "set title " << quoted(titles[p] + " (" + std::to_string(static_cast<int>(total)) + " contacts)")
       << "\n";
    gp << "plot '-' using 1:2 with lines lc rgb '#cccccc'\n-1 0\n1 0\n\n0 -1\n0 1\ne\n";
  }
  gp << "unset multiplot\nset output\n";
}

void plot_grading(const std::string& grading_csv, const std::string& png_path) {
  Gnuplot gp("gnuplot");
  gp << "set terminal " << png_terminal() << " size 800,560 font 'Sans,11'\n";
  gp << "set output " << quoted(png_path) << "\nset datafile separator ','\nset grid\nset key top left\n";
  gp << "set logscale x\nset xtics (22.4, 31.5, 40, 50, 63)\nset xlabel 'sieve size (mm)'\n"
     << "set ylabel 'percent passing by mass'\nset yrange [0:100]\n"
     << "set title 'Grading: typical 31.5/63 envelope midpoints (unverified EN 13450) and the generated "
        "beds'\n";
  gp << "plot " << quoted(grading_csv)
     << " every ::1 using 1:2 with lines lw 3 lc rgb 'black' title 'target', " << quoted(grading_csv)
     << " every ::1 using 1:3 with lines lw 2 lc rgb '" << kColours[0] << "' title 'angular stones', "
     << quoted(grading_csv) << " every ::1 using 1:4 with lines lw 2 dt 2 lc rgb '" << kColours[1]
     << "' title 'discs'\nset output\n";
}

}  // namespace dem2d::plots
