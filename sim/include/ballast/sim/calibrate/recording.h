// A laboratory recording of a compression test, as a press writes it, read into SI units.
//
// Accepted: CSV with ',' ';' or tab delimiters (detected from the header row); lines starting with '#'
// are comments; a header row whose column names carry their unit in any usual spelling
// ("displacement [mm]", "Displacement (mm)", "displacement_mm", "Force kN", "force_N", "time [s]"); with
// ';' as delimiter decimal commas are read ("12,5"). Columns: displacement (also: travel, stroke,
// position, crosshead, deformation, extension) and force (also: load) are required, time and phase
// (load/unload) optional; other columns are ignored. Units: m, cm, mm, um/µm for lengths; N, kN, MN
// for forces; s, ms, min for time. Rows are in time order. Loading and unloading are told apart by the
// phase column if present, else by the reversal of the displacement after the largest force.
// Signs: compression positive; a recording whose forces (or displacements) are mostly negative is
// flipped, and the record says so. Errors: InputError "file:line: what was expected".
//
// A sieve analysis may come with it: CSV with a sieve size column (mm) and "% passing" columns, before
// and after (read_recording_psd).
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace ballast::sim {

struct RecordedSample {
  double time_s = 0.0;  // NaN when the recording has no time column
  double displacement_m = 0.0;
  double force_N = 0.0;
  bool unloading = false;
};

struct RecordedPsd {
  std::vector<double> sieve_mm, passing_before_percent, passing_after_percent;  // before may be empty
};

struct Recording {
  std::string path;
  std::vector<RecordedSample> samples;
  std::string displacement_unit, force_unit, time_unit;  // as read from the header
  char delimiter = ',';
  bool decimal_comma = false, flipped_force = false, flipped_displacement = false;
  bool phase_column = false;
  std::size_t peak_index = 0;  // the sample of the largest force
  double peak_force_N = 0.0;
  // The sensor noise of the force signal (N), estimated from the scatter of second differences of
  // consecutive samples on the loading branch (median absolute deviation / 0.6745 / sqrt(6)).
  double force_noise_N = 0.0;
  double displacement_noise_m = 0.0;
  std::optional<RecordedPsd> psd;
};

Recording read_recording(const std::string& path);
// The press's crosshead speed on the loading branch (m/s): displacement over time from the first
// sample to the peak's. None without a time column or when the loading branch does not advance.
std::optional<double> loading_speed_m_s(const Recording& r);
RecordedPsd read_recording_psd(const std::string& path);

}  // namespace ballast::sim
