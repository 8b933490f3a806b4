#include "ballast/output/curve_files.h"

#include "ballast/shape/io/atomic_file.h"

namespace ballast::output {

void write_curve_csv(const std::string& path, const sim::LoadTestResult& r) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    os << "time_s,plate_displacement_m,crosshead_displacement_m,force_N,phase,breaks\n";
    os.precision(10);
    for (const sim::CurveSample& s : r.curve)
      os << s.time_s << ',' << s.plate_m << ',' << s.crosshead_m << ',' << s.force_N << ',' << sim::to_string(s.phase) << ','
         << s.breaks << '\n';
  });
}

void write_events_csv(const std::string& path, const sim::LoadTestResult& r) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    os << "time_s,step,plate_displacement_m,crosshead_displacement_m,force_N,parent,fragments,fragment_volumes_m3,"
          "parent_volume_m3,parent_r_eq_m,von_mises_Pa,strength_Pa,sigma_I_Pa,sigma_II_Pa,sigma_III_Pa\n";
    os.precision(10);
    for (const sim::BreakRecord& b : r.breaks) {
      const sim::BreakEvent& e = b.event;
      os << e.time_s << ',' << e.step << ',' << b.plate_m << ',' << b.crosshead_m << ',' << b.force_N << ',' << e.parent << ',';
      for (size_t j = 0; j < e.fragments.size(); ++j) os << (j ? " " : "") << e.fragments[j];
      os << ',';
      for (size_t j = 0; j < e.fragment_volumes_m3.size(); ++j) os << (j ? " " : "") << e.fragment_volumes_m3[j];
      os << ',' << e.parent_volume_m3 << ',' << e.parent_r_eq_m << ',' << e.von_mises_Pa << ',' << e.strength_Pa << ','
         << e.principal_Pa.x() << ',' << e.principal_Pa.y() << ',' << e.principal_Pa.z() << '\n';
    }
  });
}

void write_psd_csv(const std::string& path, const sim::Psd& before, const sim::Psd& after) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    os << "sieve_mm,passing_before_percent,passing_after_percent\n";
    for (size_t i = 0; i < before.sieve_mm.size(); ++i)
      os << before.sieve_mm[i] << ',' << before.passing_percent[i] << ',' << after.passing_percent[i] << '\n';
  });
}

}  // namespace ballast::output
