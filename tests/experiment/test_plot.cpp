// Figures through gnuplot and the tables behind them (CSV, .dat, Markdown, CSV reader).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "experiment/io.hpp"
#include "experiment/plot.hpp"
#include "experiment/machine.hpp"
#include "experiment/table.hpp"

namespace fs = std::filesystem;
using namespace frugal::experiment;

namespace {
std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("frugal-test-plot-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}
}  // namespace

TEST(Table, CsvDatAndMarkdownAgree) {
  Table t({"r", "label", "error_m", "fell", "missing"});
  t.row().add(1).add("cold start").add(1.25e-4).add(false).add_empty();
  t.row().add(22).add("warm").add(std::nan("")).add(true).add(0.5);
  EXPECT_EQ(t.csv(), "r,label,error_m,fell,missing\n1,cold start,0.000125,false,\n22,warm,nan,true,0.5\n");
  EXPECT_EQ(t.dat(), "# 1:r 2:label 3:error_m 4:fell 5:missing\n1 cold_start 0.000125 0 NaN\n22 warm NaN 1 0.5\n");
  const std::string md = t.markdown();
  EXPECT_NE(md.find("| r | label | error_m | fell | missing |"), std::string::npos);
  EXPECT_NE(md.find("| 1 | cold start | 0.000125 | false | – |"), std::string::npos);
  Table f({"f_u_hz"});
  f.row().add(200.0 / 3);
  EXPECT_NE(f.markdown().find("| 66.67 |"), std::string::npos);  // readable in the report
  EXPECT_EQ(f.csv(), "f_u_hz\n66.6666666667\n");                 // full precision in the data
}

TEST(Table, IncompleteRowsAndBadCellsAreErrors) {
  Table t({"a", "b"});
  EXPECT_THROW(t.add(1), std::logic_error);  // before row()
  t.row().add(1);
  EXPECT_THROW(t.csv(), std::logic_error);
  EXPECT_THROW(t.row(), std::logic_error);
  Table u({"a"});
  u.row();
  EXPECT_THROW(u.add("x,y"), std::invalid_argument);
  u.add(1);
  EXPECT_THROW(u.add(2), std::logic_error);
}

TEST(Table, ReadCsvRoundTripsNumbers) {
  const std::string dir = fresh_dir("csv");
  Table t({"x", "y", "note"});
  const double x = 0.1 + 0.2, y = 1.0 / 3.0;
  t.row().add(x).add(y).add_empty();
  write_file_atomic(dir + "/t.csv", t.csv());
  const auto rows = read_csv(dir + "/t.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(std::stod(rows[0].at("x")), x, 1e-12 * x);
  EXPECT_NEAR(std::stod(rows[0].at("y")), y, 1e-12 * y);
  EXPECT_EQ(rows[0].at("note"), "");
  write_file_atomic(dir + "/bad.csv", "a,b\n1,2,3\n");
  EXPECT_THROW(read_csv(dir + "/bad.csv"), std::runtime_error);
}

TEST(Plot, ScriptHasLogScalesLabelsAndThresholds) {
  Figure f;
  Panel p;
  p.title = "errors";
  p.xlabel = "noise I [-]";
  p.ylabel = "hand position error [m]";
  p.logx = p.logy = true;
  p.series.push_back({"max", "d.dat", "1:2", "linespoints", "lw 2"});
  p.thresholds.push_back({1e-3, "Table I"});
  f.panels = {p};
  const std::string s = gnuplot_script(f, "out.png", "pngcairo");
  for (const char* part : {"set terminal pngcairo", "set output 'out.png'", "set logscale x", "set logscale y",
                           "set ylabel 'hand position error [m]'", "'d.dat' using 1:2 with linespoints lw 2 title 'max'",
                           "0.001 with lines", "title 'Table I'"})
    EXPECT_NE(s.find(part), std::string::npos) << part << "\n" << s;
  Figure too_many = f;
  too_many.panels.push_back(p);
  EXPECT_THROW(gnuplot_script(too_many, "x.png", "png"), std::invalid_argument);
  EXPECT_EQ(gnuplot_quote("it's"), "'it''s'");
}

TEST(Plot, RendersAPngWithGnuplot) {
  const std::string dir = fresh_dir("render");
  Table t({"x", "y"});
  for (int i = 1; i <= 10; ++i) t.row().add(std::pow(10.0, -i)).add(1e-4 * i);
  write_file_atomic(dir + "/d.dat", t.dat());
  Figure f;
  f.cols = 2;
  Panel p;
  p.title = "a";
  p.xlabel = "x [-]";
  p.ylabel = "y [m]";
  p.logx = true;
  p.series.push_back({"y", "d.dat", "1:2"});
  p.thresholds.push_back({5e-4, "limit"});
  f.panels = {p, p};
  const std::string png = render_figure(f, dir, "fig");
  EXPECT_EQ(png, dir + "/fig.png");
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(png), 2000u);
  EXPECT_TRUE(fs::is_regular_file(dir + "/fig.gp"));
}

TEST(Plot, GnuplotErrorsAreReportedWithItsOutput) {
  const std::string dir = fresh_dir("broken");
  Figure f;
  Panel p;
  p.series.push_back({"y", "d.dat", "1:2", "nosuchstyle"});
  f.panels = {p};
  write_file_atomic(dir + "/d.dat", "1 2\n2 3\n");
  try {
    render_figure(f, dir, "fig");
    FAIL() << "expected gnuplot to fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot failed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fig.gp"), std::string::npos) << e.what();
  }
}

TEST(Machine, DescribesCpuAndBuild) {
  const MachineInfo m = machine_info();
  EXPECT_FALSE(m.cpu_model.empty());
  EXPECT_GE(m.logical_cpus, 1);
  EXPECT_FALSE(m.build.empty());
}
