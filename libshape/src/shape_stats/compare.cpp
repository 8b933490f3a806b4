#include "ballast/shape/shape_stats/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace ballast {

std::string p_text(double p, bool clipped) {
  char buf[32];
  if (clipped && p <= 0.001) return "< 0.001";
  if (clipped && p >= 0.25) return "> 0.25";
  if (p < 1e-15) return "< 1e-15";  // below double resolution of 1 - P(D < d)
  if (p < 1e-4)
    std::snprintf(buf, sizeof buf, "%.1e", p);
  else
    std::snprintf(buf, sizeof buf, "%.4f", p);
  return buf;
}

StatisticComparison compare_statistic(const Statistic& a, const Statistic& b, const CompareOptions& options) {
  if (a.name != b.name) throw std::invalid_argument("compare: statistics " + a.name + " and " + b.name + " differ");
  if (a.values.empty() || b.values.empty())
    throw std::invalid_argument("compare: statistic " + a.name + " has no values in " +
                                (a.values.empty() ? "set A" : "set B"));
  StatisticComparison c;
  c.name = a.name, c.unit = a.unit, c.label = a.label, c.display_unit = a.display_unit;
  c.display_factor = a.display_factor, c.pooled = a.pooled;
  c.a = mean_ci(a.values, options.confidence);
  c.b = mean_ci(b.values, options.confidence);
  // Sorted once here; the tests and distances detect sorted input and skip their own sorts.
  std::vector<double> sa = a.values, sb = b.values;
  std::sort(sa.begin(), sa.end());
  std::sort(sb.begin(), sb.end());
  c.ks = ks_test(sa, sb);
  if ((sa.front() == sa.back() && sb.front() == sb.back() && sa.front() == sb.front()) || sa.size() + sb.size() < 4) {
    // One value in both (nothing to test, and no difference), or too few values for the AD variance.
    c.ad_defined = false;
    c.ad.p = 1.0;
    c.ad.t = std::numeric_limits<double>::quiet_NaN();
  } else {
    c.ad = anderson_darling_ksample({sa, sb});
  }
  c.wasserstein = wasserstein_distance(sa, sb);
  c.l2 = cdf_l2_distance(sa, sb);
  c.differs = c.ks.p < options.alpha || (c.ad_defined && c.ad.p < options.alpha);
  if (c.differs)
    c.verdict = "differs (KS p " + std::string(c.ks.p < 1e-15 ? "" : "= ") + p_text(c.ks.p, false) + ", AD p " +
                (c.ad.p_clipped ? "" : "= ") + p_text(c.ad.p, c.ad.p_clipped) + ")";
  else
    c.verdict = "no significant difference";
  return c;
}

SetComparison compare_sets(const SetDescriptors& a, const SetDescriptors& b, const CompareOptions& options) {
  if (a.rocks.empty() || b.rocks.empty())
    throw std::invalid_argument(std::string("compare: set ") + (a.rocks.empty() ? "A" : "B") + " holds no rocks");
  if (a.filter.min_face_area_fraction != b.filter.min_face_area_fraction ||
      a.filter.min_edge_length_ratio != b.filter.min_edge_length_ratio)
    throw std::invalid_argument("compare: the sets were described with different small-face filters");
  if (!(options.alpha > 0.0 && options.alpha < 1.0))
    throw std::invalid_argument("compare: alpha must be between 0 and 1");
  SetComparison r;
  r.options = options;
  r.filter = a.filter;
  const auto sa = a.statistics(), sb = b.statistics();
  for (size_t i = 0; i < sa.size(); ++i) r.statistics.push_back(compare_statistic(sa[i], sb[i], options));
  return r;
}

const StatisticComparison& SetComparison::find(const std::string& name) const {
  for (const auto& s : statistics)
    if (s.name == name) return s;
  throw std::out_of_range("compare: no statistic named " + name);
}

std::vector<std::string> seed_table_statistics() {
  return {"faces_filtered", "vertices_filtered", "face_area_m2", "face_angle_deg", "dihedral_angle_deg"};
}

namespace {

nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json ci_json(const MeanCI& m) {
  return {{"n", m.n},
          {"mean", finite_or_null(m.mean)},
          {"sd", finite_or_null(m.sd)},
          {"ci_half_width", finite_or_null(m.half_width)},
          {"ci_low", finite_or_null(m.mean - m.half_width)},
          {"ci_high", finite_or_null(m.mean + m.half_width)}};
}

}  // namespace

nlohmann::json SetComparison::to_json() const {
  nlohmann::json stats = nlohmann::json::array();
  for (const auto& s : statistics) {
    stats.push_back({{"name", s.name},
                     {"label", s.label},
                     {"unit", s.unit},
                     {"pooled", s.pooled},
                     {"a", ci_json(s.a)},
                     {"b", ci_json(s.b)},
                     {"ks", {{"d", s.ks.d}, {"p", s.ks.p}, {"p_method", s.ks.exact ? "exact" : "asymptotic"}}},
                     {"anderson_darling",
                      s.ad_defined ? nlohmann::json{{"a2akn", s.ad.a2akn},
                                                    {"a2kn", s.ad.a2kn},
                                                    {"t", s.ad.t},
                                                    {"p", s.ad.p},
                                                    {"p_clipped", s.ad.p_clipped}}
                                   : nlohmann::json{{"note", "both samples hold one and the same value"}, {"p", 1.0}}},
                     {"wasserstein", s.wasserstein},
                     {"cdf_l2", s.l2},
                     {"differs", s.differs},
                     {"verdict", s.verdict}});
  }
  return {{"alpha", options.alpha},
          {"confidence", options.confidence},
          {"verdict_rule",
           "a statistic differs when the Kolmogorov-Smirnov or the Anderson-Darling p-value is below "
           "alpha; no correction for multiple statistics; pooled per-face values are not independent"},
          {"small_face_filter",
           {{"min_face_area_fraction", filter.min_face_area_fraction},
            {"min_edge_length_ratio", filter.min_edge_length_ratio},
            {"text", filter.text()}}},
          {"statistics", stats}};
}

nlohmann::json statistic_summary(const Statistic& s, double confidence) {
  nlohmann::json j = {{"label", s.label}, {"unit", s.unit}, {"pooled", s.pooled}, {"n", s.values.size()}};
  if (s.values.empty()) return j;
  const MeanCI m = mean_ci(s.values, confidence);
  std::vector<double> v = s.values;
  std::sort(v.begin(), v.end());
  // Percentile q by linear interpolation between order statistics (Hyndman & Fan type 7).
  auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    const double frac = pos - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] + frac * (v[i + 1] - v[i]) : v[i];
  };
  j["mean"] = m.mean;
  j["sd"] = finite_or_null(m.sd);
  j["ci_confidence"] = confidence;
  j["ci_half_width"] = finite_or_null(m.half_width);
  j["min"] = v.front();
  j["max"] = v.back();
  j["median"] = quantile(0.5);
  nlohmann::json pct = nlohmann::json::object();
  for (int q = 5; q < 100; q += 5) pct[std::to_string(q)] = quantile(q / 100.0);
  j["percentiles"] = pct;
  if (s.pooled) {
    double lo = v.front(), hi = v.back();
    if (hi == lo) hi = lo + 1.0;
    const int bins = 20;
    std::vector<double> edges(bins + 1);
    for (int i = 0; i <= bins; ++i) edges[i] = lo + (hi - lo) * i / bins;
    std::vector<long> counts(bins, 0);
    for (double x : v) counts[std::min(bins - 1, static_cast<int>((x - lo) / (hi - lo) * bins))]++;
    j["histogram"] = {{"edges", edges}, {"counts", counts}, {"note", "20 equal bins from min to max, last bin closed"}};
  }
  return j;
}

}  // namespace ballast
