#pragma once
// Shared by the Google Benchmark programs: a loop over varied inputs, and a reporter that
// prints the console table as usual and keeps the time per iteration of every benchmark by
// name, so that a program can print a summary against its targets after the table.
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace slipstep::bench {

/// Times fn(i) for i cycling over [0, n): varied inputs keep branch predictors and caches
/// from learning one case.
template <class Fn>
void cycle(benchmark::State& state, std::size_t n, Fn fn) {
  if (n == 0) {
    state.SkipWithError("no input");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    auto result = fn(i);
    benchmark::DoNotOptimize(result);
    if (++i == n) i = 0;  // not i % n: a division per call is measurable at this scale
  }
  state.SetItemsProcessed(state.iterations());
}

class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  SummaryReporter() : ConsoleReporter(OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) record(run);
  }

  /// Real time per iteration [ns]: the median over repetitions if there were any, else the
  /// mean of the runs; NaN if the benchmark did not run or failed.
  [[nodiscard]] double ns(const std::string& benchmark_name) const {
    const auto it = timings_.find(benchmark_name);
    if (it == timings_.end() || it->second.failed) return kNaN;
    const Timing& t = it->second;
    if (!std::isnan(t.median_ns)) return t.median_ns;
    return t.runs > 0 ? t.sum_ns / t.runs : kNaN;
  }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  struct Timing {
    double sum_ns = 0.0;
    int runs = 0;
    double median_ns = kNaN;
    bool failed = false;
  };

  void record(const Run& run) {
    // function_name, not benchmark_name(): the latter carries /repeats:N and _median.
    Timing& t = timings_[run.run_name.function_name];
    if (run.error_occurred) {
      t.failed = true;
      return;
    }
    const double v =
        run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit) * 1e9;
    if (run.run_type == Run::RT_Iteration) {
      t.sum_ns += v;
      ++t.runs;
    } else if (run.aggregate_name == "median") {
      t.median_ns = v;
    }
  }

  std::map<std::string, Timing> timings_;
};

}  // namespace slipstep::bench
