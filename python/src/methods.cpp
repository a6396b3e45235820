/// \file
/// The contract's methods for Python (segment, plan, experiment, execute, walk, campaign) and
/// the pieces of a campaign that Python's Dask runner spreads over a cluster. Every method
/// reads its params with the service's readers (app/jobs/method_params.hpp) and calls the same
/// use case (app/jobs/jobs.hpp), so a Python answer is the service's answer. Documents cross as
/// JSON text; the Python side (slipstep/__init__.py) turns them into dicts.
///
/// A method runs on a thread of its own while the calling thread waits with the GIL released,
/// waking every 20 ms to let Python handle signals: Ctrl-C sets the method's stop token (the
/// service's $/cancelRequest path), the work stops within milliseconds and KeyboardInterrupt is
/// raised. Limits are the CLI's (none beyond the readers' own): the caller owns the process.

#include "methods.hpp"

#include <chrono>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <future>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

#include <slipstep/common/field_error.hpp>
#include <slipstep/common/stop_token.hpp>
#include <slipstep/io/campaign_codec.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/io/json_parse.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/io/walk_codec.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/render/view_html.hpp>
#include <slipstep/regulation/regulation.hpp>
#include <slipstep/terrain/terrain.hpp>

#include "jobs/jobs.hpp"
#include "jobs/method_params.hpp"

namespace py = pybind11;

namespace slipstep::python {
namespace {

using common::FieldError;
using io::Json;
namespace jobs = app::jobs;

Json parseParams(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  Json j = io::parseJsonNoDuplicateKeys<Json>(in, what);
  if (!j.is_object()) throw FieldError(what, "must be a JSON object (a dict)");
  return j;
}

// No bounds beyond the readers' own: a Python caller runs its own process (as the CLI's user).
jobs::MethodLimits unbounded() {
  jobs::MethodLimits l;
  l.max_candidates = std::numeric_limits<double>::infinity();
  l.max_execute_steps = std::numeric_limits<std::size_t>::max();
  l.max_experiment_steps = std::numeric_limits<int>::max();
  return l;
}

// Runs work(stop) on its own thread; the caller waits with the GIL released and, between
// waits, lets Python run its signal handlers. A handler that raises (Ctrl-C) stops the work and
// its exception propagates once the work has ended.
std::string interruptible(const std::function<std::string(const std::atomic<bool>* stop)>& work) {
  auto stop = std::make_shared<std::atomic<bool>>(false);
  std::packaged_task<std::string()> task([&work, stop] { return work(stop.get()); });
  std::future<std::string> result = task.get_future();
  std::thread runner(std::move(task));
  for (;;) {
    bool ready = false;
    {
      py::gil_scoped_release release;
      ready = result.wait_for(std::chrono::milliseconds(20)) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      stop->store(true);
      {
        py::gil_scoped_release release;
        runner.join();
      }
      throw py::error_already_set();
    }
  }
  runner.join();
  return result.get();  // rethrows the work's exception (translated by pybind11)
}

std::string segment(const std::string& params_text) {
  const Json params = parseParams(params_text, "(params)");
  return interruptible([&](const std::atomic<bool>* flag) {
    return jobs::segmentParams(params, unbounded(), common::StopToken(flag)).dump();
  });
}

std::string plan(const std::string& params_text, const std::string& base_dir) {
  const Json params = parseParams(params_text, "(params)");
  return interruptible([&](const std::atomic<bool>* flag) {
    const common::StopToken stop(flag);
    const jobs::PlanJob job = jobs::readPlanParams(params, unbounded(), nullptr, base_dir);
    const planner::Plan p = planner::plan(job.request, stop);
    return (job.model ? io::planToJson(p, job.request, *job.model) : io::planToJson(p, job.request)).dump();
  });
}

std::string experiment(const std::string& params_text, const std::string& base_dir) {
  const Json params = parseParams(params_text, "(params)");
  return interruptible([&](const std::atomic<bool>* flag) {
    const common::StopToken stop(flag);
    io::ExperimentRequest er = jobs::readExperimentParams(params, unbounded(), base_dir);
    er.spec.stop = stop;
    const dynamics::SlipParams slip(er.slip);
    const terrain::Terrain terrain(er.terrain);
    return io::experimentToJson(er, regulation::runExperiment(slip, terrain, er.spec)).dump();
  });
}

std::string execute(const std::string& params_text, const std::string& base_dir) {
  const Json params = parseParams(params_text, "(params)");
  return interruptible([&](const std::atomic<bool>* flag) {
    const common::StopToken stop(flag);
    const jobs::ExecuteInput job = jobs::readExecuteParams(params, unbounded(), base_dir);
    jobs::JobControl control;
    control.stop = stop;
    return jobs::executionReport(job, jobs::execute(job, control)).dump();
  });
}

std::string walk(const std::string& params_text, const std::string& base_dir) {
  const Json params = parseParams(params_text, "(params)");
  return interruptible([&](const std::atomic<bool>* flag) {
    const common::StopToken stop(flag);
    const io::WalkRequest wr = io::readWalkRequest(params, base_dir);
    jobs::JobControl control;
    control.stop = stop;
    return io::walkToJson(jobs::walk(wr, control)).dump();
  });
}

// The browser viewer's page (`slipstep view`): {plan, report?, trajectory?, model?, terrain?,
// rate?, title?} -> the HTML text. The plan's model file resolves against base_dir.
std::string view(const std::string& params_text, const std::string& base_dir) {
  const Json params = parseParams(params_text, "(params)");
  io::checkFields(params, "", {"plan", "report", "trajectory", "model", "terrain", "rate", "title"});
  render::ViewSources src;
  src.plan = io::planFromJson(io::required(params, "plan", ""));
  if (const Json* t = io::optional(params, "terrain")) src.terrain = io::terrainFromJson(*t, "terrain").spec();
  else if (src.plan.terrain) src.terrain = *src.plan.terrain;
  else throw FieldError("terrain", "the plan carries no terrain (plans made with `model` do); give terrain");
  if (const Json* r = io::optional(params, "rate"))
    src.plan_rate = io::readInRange(*r, "rate", {1.0, 1000.0, "[1, 1000] frames per second"});
  if (const Json* t = io::optional(params, "title")) src.title = io::readString(*t, "title");
  std::optional<multibody::Robot> robot;
  if (const Json* r = io::optional(params, "report")) {
    src.report = *r;
    std::optional<std::string> model_file;
    if (const Json* m = io::optional(params, "model")) model_file = io::readString(*m, "model", true);
    robot = io::modelForPlan(src.plan, base_dir, model_file, "model", "plan.");
    src.robot = &*robot;
    if (const Json* t = io::optional(params, "trajectory")) src.trajectory = *t;
  } else if (io::optional(params, "trajectory")) {
    throw FieldError("trajectory", "a plan is animated from its own SLIP motion (see rate); a trajectory goes with a report");
  }
  py::gil_scoped_release release;
  return render::viewHtml(render::viewData(src));
}

// The contract's `campaign` on this machine's threads: {outcome, summary}.
std::string campaignThreads(const std::string& params_text) {
  const Json params = parseParams(params_text, "(params)");
  return interruptible([&](const std::atomic<bool>* flag) {
    jobs::CampaignJob job = jobs::readCampaignParams(params);
    job.options.stop = flag;  // stopped: the running runs are dropped, a rerun redoes them
    const jobs::CampaignOutcome out = jobs::runCampaign(job.campaign, job.options);
    Json summary = jobs::writeCampaignSummary(job.campaign, job.options.out_dir);
    return Json{{"outcome", jobs::toJson(out)}, {"summary", std::move(summary)}}.dump();
  });
}

// ---- campaigns over Dask: the driver's and the workers' halves ---------------------------------

// A campaign read once per (document, base folder) in each process: a Dask worker runs many
// runs of one campaign, and reading it (its models, gaits and a trial of every generator) costs
// more than a short run's set-up.
std::shared_ptr<const io::Campaign> campaignOf(const std::string& doc_text, const std::string& base_dir) {
  static std::mutex mutex;
  static std::string key;
  static std::shared_ptr<const io::Campaign> cached;
  std::lock_guard<std::mutex> lock(mutex);
  std::string k = base_dir + '\n' + doc_text;
  if (!cached || k != key) {
    cached = std::make_shared<const io::Campaign>(io::readCampaign(parseParams(doc_text, "campaign"), base_dir));
    key = std::move(k);
  }
  return cached;
}

const io::CampaignRunKey& runAt(const io::Campaign& c, std::size_t index, std::vector<io::CampaignRunKey>& keys) {
  keys = io::campaignRuns(c);
  if (index >= keys.size())
    throw FieldError("index", "must be below the campaign's " + std::to_string(keys.size()) + " runs");
  return keys[index];
}

// What the driver needs before submitting: the campaign's identity, its runs file and the runs
// of the shard not yet in out_dir (a torn last line is cut, another campaign's lines refused).
// An empty out_dir is the CLI's default, out/campaigns/NAME.
py::dict campaignTodo(const std::string& doc_text, const std::string& base_dir, const std::string& out_arg,
                      const std::string& shard_text) {
  const auto c = campaignOf(doc_text, base_dir);
  const std::string out_dir =
      out_arg.empty() ? jobs::defaultCampaignOut(*c) : out_arg;
  const io::Shard shard = shard_text.empty() ? io::Shard{} : io::readShard(shard_text, "shard");
  std::filesystem::create_directories(out_dir);
  const jobs::CampaignTodo todo = jobs::campaignTodo(*c, out_dir, shard);
  py::list runs;
  for (const io::CampaignRunKey& k : todo.runs) runs.append(py::make_tuple(k.index, k.id));
  py::dict d;
  d["name"] = c->name;
  d["digest"] = c->digest;
  d["out"] = out_dir;
  d["runs_file"] = jobs::campaignRunsFile(out_dir, shard);
  d["in_shard"] = todo.in_shard;
  d["skipped"] = todo.skipped;
  d["runs"] = runs;
  return d;
}

// One run (jobs::runCampaignCase) -> its line's JSON text, without a newline.
std::string campaignRun(const std::string& doc_text, const std::string& base_dir, std::size_t index) {
  const auto c = campaignOf(doc_text, base_dir);
  std::vector<io::CampaignRunKey> keys;
  const io::CampaignRunKey& k = runAt(*c, index, keys);
  return interruptible([&](const std::atomic<bool>* flag) {
    return jobs::runCampaignCase(*c, k, nullptr, common::StopToken(flag)).dump();
  });
}

std::string campaignErrorLine(const std::string& doc_text, const std::string& base_dir, std::size_t index,
                              const std::string& detail) {
  const auto c = campaignOf(doc_text, base_dir);
  std::vector<io::CampaignRunKey> keys;
  return jobs::campaignErrorLine(*c, runAt(*c, index, keys), detail).dump();
}

std::string campaignSummary(const std::string& doc_text, const std::string& base_dir, const std::string& out_dir) {
  const auto c = campaignOf(doc_text, base_dir);
  py::gil_scoped_release release;
  return jobs::writeCampaignSummary(*c, out_dir).dump();
}

}  // namespace

void bindMethods(py::module_& m) {
  m.def("segment_json", &segment, py::arg("params"), "segment: params JSON text -> segmentation JSON text");
  m.def("plan_json", &plan, py::arg("params"), py::arg("base_dir"), "plan: a plan request -> the slipstep.plan/1 document");
  m.def("experiment_json", &experiment, py::arg("params"), py::arg("base_dir"), "experiment: request + regulate -> the experiment");
  m.def("execute_json", &execute, py::arg("params"), py::arg("base_dir"), "execute: {plan, model?, ...} -> the execution report");
  m.def("view_html", &view, py::arg("params"), py::arg("base_dir"),
        "view: {plan, report?, trajectory?, ...} -> the viewer's self-contained HTML page");
  m.def("walk_json", &walk, py::arg("params"), py::arg("base_dir"), "walk: a walk request -> the walk document");
  m.def("campaign_threads_json", &campaignThreads, py::arg("params"),
        "campaign on this process's threads: {campaign|campaign_file, out, jobs, shard} -> {outcome, summary}");
  m.def("campaign_todo", &campaignTodo, py::arg("campaign"), py::arg("base_dir"), py::arg("out_dir"),
        py::arg("shard"));
  m.def("campaign_run", &campaignRun, py::arg("campaign"), py::arg("base_dir"), py::arg("index"));
  m.def("campaign_error_line", &campaignErrorLine, py::arg("campaign"), py::arg("base_dir"), py::arg("index"),
        py::arg("detail"));
  m.def("campaign_summary", &campaignSummary, py::arg("campaign"), py::arg("base_dir"), py::arg("out_dir"));
}

}  // namespace slipstep::python
