/// \file
/// slipstep_bench_service: where a `jump` request's time goes inside the service, stage by
/// stage, on the stored request (data/requests/jump_fig3.json) as a client sends it: the
/// profile behind the service's fast jump path (app/service/plain_jump.hpp).
///
/// - General path: nlohmann's lexer alone (a SAX pass that builds nothing), the DOM parse, and
///   io::readJumpRequest from the DOM: what every line cost before the fast path.
/// - Fast path: the plain reader with a fresh memo (a new robot on every line) and with the
///   memo of the previous line (the same robot, the common case).
/// - Both: io::evaluate (the closed form itself) and writing the answer, with and without the
///   `slip` object remembered.
/// - The whole line through RpcService::handleLine (answers dropped), fast path on and off.
/// The pipes add about 1 us per jump on top (slipstep_soak_service measures that end to end).

#include <fstream>
#include <string>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/json_writer.hpp>

#include "service/plain_jump.hpp"
#include "service/rpc_service.hpp"

namespace {

using Json = nlohmann::ordered_json;
namespace io = slipstep::io;
namespace app = slipstep::app;

const std::string& params() {
  static const std::string text = [] {
    std::ifstream in(std::string(SLIPSTEP_DATA_DIR) + "/requests/jump_fig3.json");
    return Json::parse(in).dump();
  }();
  return text;
}

const std::string& requestLine() {
  static const std::string line = "{\"jsonrpc\":\"2.0\",\"id\":17,\"method\":\"jump\",\"params\":" + params() + "}";
  return line;
}

struct NullSax : nlohmann::json_sax<Json> {
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }
};

void BM_GeneralLexOnly(benchmark::State& state) {
  const std::string& l = requestLine();
  for (auto _ : state) {
    NullSax sax;
    benchmark::DoNotOptimize(Json::sax_parse(l.begin(), l.end(), &sax));
  }
}
void BM_GeneralParseDom(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(Json::parse(requestLine()));
}
void BM_GeneralReadFromDom(benchmark::State& state) {
  const Json j = Json::parse(requestLine());
  for (auto _ : state) {
    io::JumpRequest r;
    io::readJumpRequest(j["params"], r);
    benchmark::DoNotOptimize(r);
  }
}
void BM_PlainReadNewSlip(benchmark::State& state) {
  for (auto _ : state) {
    io::PlainSlipMemo memo;  // empty: the slip is read and validated
    app::PlainJump pj;
    benchmark::DoNotOptimize(app::readPlainJump(requestLine(), pj, &memo));
  }
}
void BM_PlainReadSameSlip(benchmark::State& state) {
  io::PlainSlipMemo memo;
  for (auto _ : state) {
    app::PlainJump pj;
    benchmark::DoNotOptimize(app::readPlainJump(requestLine(), pj, &memo));
  }
}
// The closed form with its SlipParams built (the general path) and with them built once (the
// fast path builds them once per line and passes them on).
void BM_Evaluate(benchmark::State& state) {
  io::JumpRequest r;
  io::readJumpRequest(Json::parse(params()), r);
  for (auto _ : state) benchmark::DoNotOptimize(io::evaluate(r));
}
void BM_EvaluateBuiltSlip(benchmark::State& state) {
  io::JumpRequest r;
  io::readJumpRequest(Json::parse(params()), r);
  const slipstep::dynamics::SlipParams p(r.slip);
  for (auto _ : state) benchmark::DoNotOptimize(io::evaluate(r, p));
}
void BM_WriteAnswer(benchmark::State& state) {
  io::JumpRequest r;
  io::readJumpRequest(Json::parse(params()), r);
  const slipstep::dynamics::SlipParams p(r.slip);
  const slipstep::dynamics::Jump jump = io::evaluate(r, p);
  const std::string slip_text = state.range(0) ? io::slipToJsonText(p) : std::string();
  for (auto _ : state) {
    std::string line;
    line.reserve(1536);
    io::JsonWriter w(line);
    io::writeJumpResult(w, p, jump, slip_text);
    benchmark::DoNotOptimize(line);
  }
}
void BM_WholeLine(benchmark::State& state) {
  app::ServiceOptions o;
  if (!state.range(0)) o.limits.plain_jump = 0;
  std::size_t bytes = 0;
  app::RpcService service(o, [&](const std::string& l) { bytes += l.size(); });
  for (auto _ : state) service.handleLine(std::string_view(requestLine()));
  benchmark::DoNotOptimize(bytes);
}

BENCHMARK(BM_GeneralLexOnly);
BENCHMARK(BM_GeneralParseDom);
BENCHMARK(BM_GeneralReadFromDom);
BENCHMARK(BM_PlainReadNewSlip);
BENCHMARK(BM_PlainReadSameSlip);
BENCHMARK(BM_Evaluate);
BENCHMARK(BM_EvaluateBuiltSlip);
BENCHMARK(BM_WriteAnswer)->ArgName("slip_remembered")->Arg(0)->Arg(1);
BENCHMARK(BM_WholeLine)->ArgName("fast_path")->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
