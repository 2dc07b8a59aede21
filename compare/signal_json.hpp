#pragma once
/// @file signal_json.hpp
/// JSON forms of the signal analyses (sim/core/observables/signal_pdf.hpp, wavelet.hpp), shared
/// by `granular analyze SIGNAL pdf|cwt` and the validation run records (the report's
/// Figs. 16-19).
#include <algorithm>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "sim/core/observables/signal_pdf.hpp"
#include "sim/core/observables/wavelet.hpp"

namespace granular::compare {

/// {edges, density, samples, gaussian: {mu, sigma, ...}, exponential: {x0, mean_excess, ...}},
/// each fit with log_likelihood_per_sample and ks_distance.
inline nlohmann::json signal_pdf_json(const core::observables::SignalPdf& p) {
  nlohmann::json j = {{"edges", p.edges}, {"density", p.density}, {"samples", p.samples}};
  for (const core::observables::DistributionFit* f : {&p.gaussian, &p.exponential}) {
    nlohmann::json e = {{"log_likelihood_per_sample", f->log_likelihood}, {"ks_distance", f->ks_distance}};
    for (std::size_t q = 0; q < f->names.size(); ++q) e[f->names[q]] = f->values[q];
    j[f->law] = e;
  }
  return j;
}

/// The time step between the columns that keep at most `max_columns` of `n` times.
inline std::size_t column_stride(std::size_t n, std::size_t max_columns) {
  return std::max<std::size_t>(1, (n + max_columns - 1) / max_columns);
}

/// Every `stride`-th value of a per-time series.
inline std::vector<double> every(const std::vector<double>& v, std::size_t stride) {
  std::vector<double> out;
  for (std::size_t k = 0; k < v.size(); k += stride) out.push_back(v[k]);
  return out;
}

/// The modulus map with every `stride`-th time column, one row per period.
inline nlohmann::json modulus_map(const core::observables::CwtResult& r, std::size_t stride) {
  nlohmann::json map = nlohmann::json::array();
  for (std::size_t q = 0; q < r.period.size(); ++q) {
    std::vector<double> row;
    for (std::size_t k = 0; k < r.time.size(); k += stride) row.push_back(r.at(q, k));
    map.push_back(row);
  }
  return map;
}

}  // namespace granular::compare
