#pragma once
// frugal::experiment — figures with gnuplot. A Figure is described in data (panels, series read from
// whitespace-separated .dat files, threshold lines); render_figure writes NAME.gp next to the data and
// runs gnuplot on it as a subprocess, producing NAME.png. Anyone can edit and re-run the .gp script.
#include <string>
#include <vector>

namespace frugal::experiment {

struct Series {
  std::string title;
  std::string data_file;     // path relative to the figure's directory
  std::string columns;       // gnuplot `using` spec, e.g. "1:2", or "1:3:2:4" for yerrorbars
  std::string style = "linespoints";  // gnuplot `with` style: lines, points, linespoints, yerrorbars, ...
  std::string options;       // extra `with` options, e.g. "lw 2 dt 2 pt 7"
};

struct Threshold {           // horizontal dashed line, e.g. a Table I threshold
  double y = 0;
  std::string title;
  std::string color = "#cc0000";
};

struct Panel {
  std::string title, xlabel, ylabel;   // labels carry the units, e.g. "hand position error [m]"
  bool logx = false, logy = false;
  std::vector<Series> series;
  std::vector<Threshold> thresholds;
  std::vector<std::string> commands;   // raw gnuplot commands for this panel (tics, ranges, labels)
  std::string key = "top left";        // legend position
};

struct Figure {
  int width_px = 1400, height_px = 480;
  int rows = 1, cols = 1;              // multiplot layout; panels fill it row by row
  std::string title;
  std::vector<Panel> panels;
};

// Absolute path of gnuplot found on PATH; throws std::runtime_error naming the Debian package if absent.
std::string gnuplot_executable();
// "pngcairo" when this gnuplot has it (anti-aliased), else "png".
std::string png_terminal();
// The gnuplot script that draws the figure into png_file (paths as written into the script).
std::string gnuplot_script(const Figure& figure, const std::string& png_file, const std::string& terminal);
// Writes dir/name.gp and runs gnuplot in dir, producing dir/name.png; returns the PNG's path.
// Throws std::runtime_error with gnuplot's output when it fails or produces no image.
std::string render_figure(const Figure& figure, const std::string& dir, const std::string& name);

// Quotes a string for a gnuplot script (single quotes; embedded ones doubled).
std::string gnuplot_quote(const std::string& text);

}  // namespace frugal::experiment
