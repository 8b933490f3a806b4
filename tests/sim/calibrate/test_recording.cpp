// A press's recording read into SI units, and its features: every accepted spelling, and one clear
// line naming file:line for each kind of bad file.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "ballast/sim/calibrate/features.h"
#include "ballast/sim/calibrate/problem.h"
#include "ballast/sim/calibrate/recording.h"
#include "ballast/sim/sim_error.h"

using namespace ballast::sim;
namespace fs = std::filesystem;

namespace {

std::string write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("ballast_recording_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// A load-unload test: force rises linearly to `peak_kN` over `d_peak_mm`, then falls back linearly
// to zero over the last `recovery_mm`.
std::string test_curve(char delim, bool comma, const std::string& header, double peak_kN = 10.0, double d_peak_mm = 10.0,
                       double recovery_mm = 2.0, int n = 60) {
  std::string s = "# press export\n" + header + "\n";
  auto text = [&](double v) {
    std::string t = std::to_string(v);
    if (comma)
      for (char& c : t)
        if (c == '.') c = ',';
    return t;
  };
  for (int i = 0; i <= n; ++i) {
    const double d = d_peak_mm * i / n;
    s += text(0.1 * i) + delim + text(d) + delim + text(peak_kN * i / n) + "\n";
  }
  for (int i = 1; i <= n / 2; ++i) {
    const double a = double(i) / (n / 2);
    s += text(0.1 * (n + i)) + delim + text(d_peak_mm - recovery_mm * a) + delim + text(peak_kN * (1 - a)) + "\n";
  }
  return s;
}

std::string error_of(const std::string& path) {
  try {
    read_recording(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a recording with semicolons and decimal commas, mm and kN, reads into metres and newtons", "[sim][calibrate]") {
  const auto r = read_recording(write("semi.csv", test_curve(';', true, "time [s];displacement [mm];force [kN]")));
  CHECK(r.delimiter == ';');
  CHECK(r.decimal_comma);
  REQUIRE(r.samples.size() == 91);
  CHECK(r.peak_force_N == Approx(10000.0));
  CHECK(r.samples[r.peak_index].displacement_m == Approx(0.010));
  CHECK(r.samples[30].time_s == Approx(3.0));
  CHECK_FALSE(r.samples[60].unloading);  // the reversal itself still loads
  CHECK(r.samples[61].unloading);
  CHECK(r.samples.back().force_N == Approx(0.0).margin(1e-9));
}

TEST_CASE("every usual spelling of the columns' units is read", "[sim][calibrate]") {
  const char* headers[] = {"Time (s),Displacement (mm),Force (kN)", "time_s,displacement_mm,force_kN",
                           "t [s],Crosshead [mm],Load [kN]", "time [ms],stroke [cm],force [N]"};
  const double length_scale[] = {1e-3, 1e-3, 1e-3, 1e-2};
  const double force_scale[] = {1e3, 1e3, 1e3, 1.0};
  for (int k = 0; k < 4; ++k) {
    const auto r = read_recording(write("u" + std::to_string(k) + ".csv", test_curve(',', false, headers[k])));
    INFO(headers[k]);
    CHECK(r.peak_force_N == Approx(10.0 * force_scale[k]));
    CHECK(r.samples[r.peak_index].displacement_m == Approx(10.0 * length_scale[k]));
  }
  const auto t = read_recording(write("tab.csv", test_curve('\t', false, "time [s]\tdisplacement [mm]\tforce [kN]")));
  CHECK(t.delimiter == '\t');
  CHECK(t.peak_force_N == Approx(10000.0));
}

TEST_CASE("a phase column decides loading and unloading", "[sim][calibrate]") {
  std::string s = "displacement [mm],force [kN],phase\n";
  for (int i = 0; i <= 20; ++i) s += std::to_string(0.5 * i) + "," + std::to_string(0.5 * i) + ",load\n";
  for (int i = 1; i <= 10; ++i) s += std::to_string(10.0 - 0.2 * i) + "," + std::to_string(10.0 - i) + ",unload\n";
  const auto r = read_recording(write("phase.csv", s));
  CHECK(r.phase_column);
  CHECK_FALSE(r.samples[20].unloading);
  CHECK(r.samples[21].unloading);
  CHECK(std::isnan(r.samples[0].time_s));
}

TEST_CASE("the press's loading speed from the time column: displacement over time to the peak, none without time",
          "[sim][calibrate]") {
  // test_curve: 10 mm in 6 s to the peak; in ms and cm the same speed.
  const auto r = read_recording(write("speed.csv", test_curve(',', false, "time [s],displacement [mm],force [kN]")));
  REQUIRE(loading_speed_m_s(r).has_value());
  CHECK(*loading_speed_m_s(r) == Approx(0.010 / 6.0));
  const auto ms = read_recording(write("speed_ms.csv", test_curve(',', false, "time [ms],stroke [cm],force [N]")));
  CHECK(*loading_speed_m_s(ms) == Approx(0.1 / 6e-3));
  std::string s = "displacement [mm],force [kN]\n";
  for (int i = 0; i <= 20; ++i) s += std::to_string(0.5 * i) + "," + std::to_string(0.5 * i) + "\n";
  for (int i = 1; i <= 10; ++i) s += std::to_string(10.0 - 0.2 * i) + "," + std::to_string(10.0 - i) + "\n";
  CHECK_FALSE(loading_speed_m_s(read_recording(write("no_time.csv", s))).has_value());
}

TEST_CASE("calibrate takes the laboratory's speed from the recordings' time columns unless [scenario] sets it, and says when they differ", "[sim][calibrate]") {
  // Two recordings: 10 mm and 5 mm in 6 s to the peak.
  const std::string a = write("lab_a.csv", test_curve(',', false, "time [s],displacement [mm],force [kN]"));
  const std::string b = write("lab_b.csv", test_curve(',', false, "time [s],displacement [mm],force [kN]", 10.0, 5.0));
  const std::string head = "[calibration]\nseeds = [1]\nscatter_seeds = [2, 3]\nrock_count = 20\n";
  const std::string params = "[[parameter]]\nkey = \"rock_kv_N_m3\"\nmin = 2e10\nmax = 6e11\nscale = \"log\"\n";
  const CalibrationProblem measured = read_calibration(write("c1.toml", head + "[scenario]\n" + params), {a, b});
  REQUIRE(measured.settings.lab_speed_m_s.has_value());
  CHECK(*measured.settings.lab_speed_m_s == Approx(0.5 * (0.010 / 6.0 + 0.005 / 6.0)));  // the median of two
  CHECK(measured.config_echo["lab_speed"]["per_recording_m_s"].size() == 2);
  // 100 and 50 mm/min: one clock for both, and the user is told so.
  REQUIRE(measured.notices.size() == 1);
  CHECK(measured.notices[0].find("different crosshead speeds (50 to 100 mm/min)") != std::string::npos);
  const CalibrationProblem same = read_calibration(write("c3.toml", head + "[scenario]\n" + params), {a, a});
  CHECK(same.notices.empty());
  const CalibrationProblem given = read_calibration(write("c2.toml", head + "[scenario]\nlab_speed_m_s = 1e-4\n" + params), {a, b});
  CHECK(*given.settings.lab_speed_m_s == 1e-4);
  CHECK(given.config_echo["lab_speed"]["from"] == "[scenario] lab_speed_m_s");
}

TEST_CASE("a recording in tension (negative forces and travel) is flipped to compression positive", "[sim][calibrate]") {
  std::string s = "displacement [mm],force [kN]\n";
  for (int i = 0; i <= 20; ++i) s += std::to_string(-0.5 * i) + "," + std::to_string(-0.5 * i) + "\n";
  for (int i = 1; i <= 10; ++i) s += std::to_string(-10.0 + 0.2 * i) + "," + std::to_string(-10.0 + i) + "\n";
  const auto r = read_recording(write("flip.csv", s));
  CHECK(r.flipped_force);
  CHECK(r.flipped_displacement);
  CHECK(r.peak_force_N == Approx(10000.0));
  CHECK(r.samples[r.peak_index].displacement_m == Approx(0.010));
}

TEST_CASE("bad recordings get one line naming the file and line and what was expected", "[sim][calibrate]") {
  std::string e = error_of(write("nohead.csv", "1,2\n3,4\n"));
  CHECK(e.find("nohead.csv:1:") != std::string::npos);
  CHECK(e.find("header") != std::string::npos);

  e = error_of(write("noforce.csv", "time [s],displacement [mm],temperature [C]\n1,2,3\n"));
  CHECK(e.find("noforce.csv:1:") != std::string::npos);
  CHECK(e.find("no force column") != std::string::npos);

  e = error_of(write("unit.csv", "displacement [furlong],force [kN]\n1,2\n"));
  CHECK(e.find("unit.csv:1:") != std::string::npos);
  CHECK(e.find("furlong") != std::string::npos);

  e = error_of(write("nounit.csv", "displacement,force\n1,2\n"));
  CHECK(e.find("has no unit") != std::string::npos);

  std::string text = test_curve(',', false, "time [s],displacement [mm],force [kN]");
  text.replace(text.find("\n", text.find("\n", text.find("force")) + 1) + 1, 0, "0.05,abc,1.0\n");
  e = error_of(write("text.csv", text));
  CHECK(e.find("text.csv:4:") != std::string::npos);
  CHECK(e.find("abc") != std::string::npos);

  std::string load_only = "displacement [mm],force [kN]\n";
  for (int i = 0; i <= 20; ++i) load_only += std::to_string(0.5 * i) + "," + std::to_string(0.5 * i) + "\n";
  e = error_of(write("noload.csv", load_only));
  CHECK(e.find("no unloading branch") != std::string::npos);

  e = error_of(write("short.csv", "displacement [mm],force [kN]\n1,2\n"));
  CHECK(e.find("data rows") != std::string::npos);

  e = error_of(fs::temp_directory_path().string());
  CHECK(e.find("not a regular file") != std::string::npos);
  e = error_of("/nonexistent/rec.csv");
  CHECK(e.find("no such file") != std::string::npos);
}

TEST_CASE("features: travel from the seating point at fractions of the peak, on a curve with an exact answer", "[sim][calibrate]") {
  // 2 mm of free travel, then F = 1 kN/mm to 10 kN; unloading recovers 2 mm linearly.
  std::vector<CurvePoint> c;
  for (int i = 0; i <= 200; ++i) {
    const double d = 0.012 * i / 200;  // m
    c.push_back({d, d < 0.002 ? 0.0 : 1e6 * (d - 0.002), false});
  }
  for (int i = 1; i <= 100; ++i) {
    const double a = i / 100.0;
    c.push_back({0.012 - 0.002 * a, 10000.0 * (1 - a), true});
  }
  FeatureSpec spec;
  spec.load_levels = {0.1, 0.5, 0.9};
  spec.unload_levels = {0.5, 0.05};
  const auto f = curve_features(c, 10000.0, spec);
  const auto names = feature_list(spec);
  REQUIRE(f.size() == names.size());
  REQUIRE(f.size() == 6);
  const double seat = 0.002 + 0.0002;  // 2 % of 10 kN at 1 kN/mm
  CHECK(f[0] == Approx(0.002 + 0.001 - seat).margin(1e-9));
  CHECK(f[1] == Approx(0.002 + 0.005 - seat).margin(1e-9));
  CHECK(f[2] == Approx(0.002 + 0.009 - seat).margin(1e-9));
  CHECK(f[3] == Approx(0.012 - seat).margin(1e-9));
  CHECK(f[4] == Approx(0.001).margin(1e-9));  // recovery to half the peak
  CHECK(f[5] == Approx(0.012 - 0.0019 - seat).margin(1e-9));
  CHECK(names[3].name == "max");
  CHECK(names[5].phase == "permanent");
  // The sensors' covariance: a force noise moves each crossing by sd / slope (1 kN/mm).
  const auto cov = sensor_covariance(c, 10000.0, spec, 100.0, 0.0, 1.0);
  const double seat_var = std::pow(100.0 / 1e6, 2);
  CHECK(cov[0] == Approx(2 * seat_var).epsilon(0.02));  // the crossing's own error and the seating point's
  CHECK(cov[1 * 6 + 2] == Approx(seat_var).epsilon(0.02));
  CHECK(cov[4 * 6 + 4] == Approx(std::pow(100.0 / 5e6, 2)).epsilon(0.02));  // unloading: 10 kN over 2 mm, no seating term
  CHECK(cov[4 * 6 + 0] == 0.0);
}
