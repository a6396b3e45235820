/// \file
/// Golden dump of the executors (a tool, not a test): every field of the ExecutionResult, at
/// %.17g, for the planning-vs-execution regression cases (data/regression/cases.json) and a few
/// variants of the options (corrections off, unbalanced take-off, a perturbed start, finite and
/// tiny friction, a lowered touch-down target, a start below the ground), plus the running
/// biped's sample trace. Why a byte dump: the executor refactor (one phase loop over a Plant)
/// must not change a single bit of any report, and the regression test's tolerances (and the
/// stored reports' 6-10 digits) would not see a last-bit change. Floating-point output depends
/// on the compiler and the flags, so the dump is compared between builds of one machine, not
/// stored in the repository.
///
/// Usage: dump_execution OUT_DIR [CASE_SUBSTRING...]; writes OUT_DIR/<case>.<variant>.txt.
#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/robots/garofalo5_run.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

using namespace slipstep;

namespace {

class Dump {
 public:
  explicit Dump(const std::string& file) : f_(std::fopen(file.c_str(), "w")) {
    if (!f_) throw std::runtime_error("cannot write " + file);
  }
  ~Dump() { std::fclose(f_); }
  Dump(const Dump&) = delete;
  Dump& operator=(const Dump&) = delete;

  void num(const std::string& k, double v) { std::fprintf(f_, "%s %.17g\n", k.c_str(), v); }
  void str(const std::string& k, const std::string& v) { std::fprintf(f_, "%s \"%s\"\n", k.c_str(), v.c_str()); }
  void vec(const std::string& k, const Eigen::VectorXd& v) {
    std::fprintf(f_, "%s [%td]", k.c_str(), v.size());
    for (Eigen::Index i = 0; i < v.size(); ++i) std::fprintf(f_, " %.17g", v[i]);
    std::fputc('\n', f_);
  }
  void v2(const std::string& k, const Eigen::Vector2d& v) { std::fprintf(f_, "%s %.17g %.17g\n", k.c_str(), v.x(), v.y()); }
  void apex(const std::string& k, const dynamics::ApexState& a) {
    std::fprintf(f_, "%s %.17g %.17g %.17g\n", k.c_str(), a.x, a.y, a.vx);
  }
  void flight(const std::string& k, const dynamics::FlightState& s) {
    std::fprintf(f_, "%s %.17g %.17g %.17g %.17g\n", k.c_str(), s.x, s.y, s.vx, s.vy);
  }
  void jump(const std::string& k, const dynamics::Jump& j) {
    num(k + ".status", static_cast<double>(j.status));
    str(k + ".reason", j.reason);
    apex(k + ".apex", j.apex);
    num(k + ".alpha_td", j.alpha_td);
    num(k + ".touchdown.alpha", j.touchdown.alpha);
    num(k + ".touchdown.foothold.x", j.touchdown.foothold.x);
    num(k + ".touchdown.foothold.y", j.touchdown.foothold.y);
    flight(k + ".touchdown.state", j.touchdown.state);
    num(k + ".touchdown.t_descent", j.touchdown.t_descent);
    num(k + ".has_stance", j.stance ? 1.0 : 0.0);
    num(k + ".alpha_to", j.alpha_to);
    num(k + ".l_to", j.l_to);
    flight(k + ".takeoff", j.takeoff);
    num(k + ".t_descent", j.t_descent);
    num(k + ".t_stance", j.t_stance);
    num(k + ".t_ascent", j.t_ascent);
    num(k + ".actuator.min", j.actuator.min);
    num(k + ".actuator.max", j.actuator.max);
    num(k + ".actuator_checked", j.actuator_checked ? 1.0 : 0.0);
    apex(k + ".next_apex", j.next_apex);
  }
  void correction(const std::string& k, const execution::StepCorrection& c) {
    num(k + ".touchdown_corrected", c.touchdown_corrected);
    apex(k + ".actual_apex", c.actual_apex);
    num(k + ".alpha_td_planned", c.alpha_td_planned);
    num(k + ".alpha_td_applied", c.alpha_td_applied);
    num(k + ".foothold_planned", c.foothold_planned);
    num(k + ".foothold_uncorrected", c.foothold_uncorrected);
    num(k + ".foothold_predicted", c.foothold_predicted);
    num(k + ".takeoff_corrected", c.takeoff_corrected);
    num(k + ".l_to_planned", c.l_to_planned);
    num(k + ".l_to_applied", c.l_to_applied);
    num(k + ".alpha_to_planned", c.alpha_to_planned);
    num(k + ".alpha_to_applied", c.alpha_to_applied);
    apex(k + ".next_apex_planned", c.next_apex_planned);
    apex(k + ".next_apex_uncorrected", c.next_apex_uncorrected);
    apex(k + ".next_apex_predicted", c.next_apex_predicted);
    jump(k + ".jump", c.jump);
  }
  void step(const std::string& k, const execution::ExecutedStep& s) {
    num(k + ".index", s.index);
    apex(k + ".apex_planned", s.apex_planned);
    apex(k + ".apex_achieved", s.apex_achieved);
    std::fprintf(f_, "%s.foothold %.17g %.17g %.17g %.17g\n", k.c_str(), s.foothold_planned.x, s.foothold_planned.y,
                 s.foothold_achieved.x, s.foothold_achieved.y);
    std::fprintf(f_, "%s.alpha_td %.17g %.17g %.17g\n", k.c_str(), s.alpha_td_planned, s.alpha_td_applied,
                 s.alpha_td_achieved);
    std::fprintf(f_, "%s.alpha_to %.17g %.17g %.17g\n", k.c_str(), s.alpha_to_planned, s.alpha_to_applied,
                 s.alpha_to_achieved);
    num(k + ".l_td_achieved", s.l_td_achieved);
    num(k + ".l_to_achieved", s.l_to_achieved);
    correction(k + ".correction", s.correction);
    apex(k + ".next_apex_planned", s.next_apex_planned);
    apex(k + ".next_apex_achieved", s.next_apex_achieved);
    num(k + ".t_touchdown", s.t_touchdown);
    num(k + ".t_takeoff", s.t_takeoff);
    num(k + ".impact_energy", s.impact_energy);
    num(k + ".early_liftoff", s.early_liftoff);
    for (std::size_t j = 0; j < s.torques.size(); ++j) {
      const std::string kk = k + ".torques[" + std::to_string(j) + "]";
      str(kk + ".joint", s.torques[j].joint);
      num(kk + ".peak", s.torques[j].peak);
      num(kk + ".limit", s.torques[j].limit);
    }
    num(k + ".min_normal_force", s.min_normal_force);
    num(k + ".peak_friction_use", s.peak_friction_use);
    num(k + ".max_stance_error", s.max_stance_error);
    num(k + ".zmp_margin", s.zmp_margin);
    num(k + ".step_length_command", s.step_length_command);
    num(k + ".step_height_command", s.step_height_command);
    num(k + ".speed_command", s.speed_command);
    num(k + ".gait_cost", s.gait_cost);
    num(k + ".foothold_error", s.foothold_error);
    num(k + ".apex_height_error", s.apex_height_error);
    num(k + ".apex_speed_error", s.apex_speed_error);
    num(k + ".foothold_error_rel", s.foothold_error_rel);
    num(k + ".apex_height_error_rel", s.apex_height_error_rel);
    num(k + ".apex_speed_error_rel", s.apex_speed_error_rel);
    num(k + ".foothold_forbidden", s.foothold_forbidden);
    num(k + ".within_tolerance", s.within_tolerance);
    str(k + ".note", s.note);
  }
  void result(const execution::ExecutionResult& r) {
    str("status", std::string(execution::toString(r.status)));
    str("message", r.message);
    num("first_bad_step", r.first_bad_step);
    str("fault", std::string(multibody::toString(r.fault)));
    num("fault_time", r.fault_time);
    num("steps", static_cast<double>(r.steps.size()));
    for (std::size_t i = 0; i < r.steps.size(); ++i) step("steps[" + std::to_string(i) + "]", r.steps[i]);
    num("com_path", static_cast<double>(r.com_path.size()));
    for (const Eigen::Vector3d& c : r.com_path) std::fprintf(f_, "c %.17g %.17g %.17g\n", c.x(), c.y(), c.z());
    num("figures", static_cast<double>(r.figures.size()));
    for (const execution::StickFigure& fig : r.figures) {
      std::fprintf(f_, "figure %.17g %s\n", fig.t, fig.event.c_str());
      for (const auto& l : fig.links)
        std::fprintf(f_, "  %.17g %.17g %.17g %.17g\n", l.first.x(), l.first.y(), l.second.x(), l.second.y());
    }
    num("contact_path", static_cast<double>(r.contact_path.size()));
    for (const execution::ContactSample& c : r.contact_path) {
      std::fprintf(f_, "cs %d %.17g %.17g %.17g %.17g %.17g\n", c.step, c.t, c.force.x(), c.force.y(), c.moment, c.cop);
      vec(" q", c.q);
      vec(" qd", c.qd);
      vec(" u", c.u);
    }
    num("duration", r.duration);
    num("max_foothold_error_rel", r.max_foothold_error_rel);
    num("max_apex_height_error_rel", r.max_apex_height_error_rel);
    num("max_apex_speed_error_rel", r.max_apex_speed_error_rel);
    num("energy_lost", r.energy_lost);
    num("min_zmp_margin", r.min_zmp_margin);
    str("executor", r.executor);
    str("relaxation", r.relaxation);
    num("gaits_optimised", r.gaits_optimised);
  }
  void trace(const std::vector<execution::garofalo5::RunSample>& tr) {
    num("trace", static_cast<double>(tr.size()));
    for (const execution::garofalo5::RunSample& s : tr) {
      std::fprintf(f_, "tr %d %d %d %.17g\n", s.step, s.stance ? 1 : 0, s.stance_leg, s.t);
      vec(" q", s.q);
      vec(" qd", s.qd);
    }
  }

 private:
  std::FILE* f_;
};

struct Variant {
  const char* name;
  std::function<void(execution::ExecutorOptions&)> set;
  bool guo;  ///< also for the 4-link (its gaits ignore start_offset and touchdown_lowering; nocorr solves new gaits)
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: dump_execution OUT_DIR [CASE_SUBSTRING...]\n");
    return 2;
  }
  const std::string out = argv[1];
  std::filesystem::create_directories(out);
  const std::string reg = SLIPSTEP_DATA_DIR "/regression";
  const io::Json cases = io::readRequestFile(reg + "/cases.json");
  const std::vector<Variant> variants = {
      {"base", [](execution::ExecutorOptions&) {}, true},
      {"nocorr", [](execution::ExecutorOptions& o) { o.correct_touchdown = o.correct_takeoff = false; }, true},
      {"unbalanced", [](execution::ExecutorOptions& o) { o.balanced_takeoff = false; }, false},
      {"offset", [](execution::ExecutorOptions& o) { o.start_offset = dynamics::ApexState{0.01, 0.005, 0.02}; }, false},
      {"mu05", [](execution::ExecutorOptions& o) { o.mu = 0.5; }, true},
      {"mu001", [](execution::ExecutorOptions& o) { o.mu = 0.01; }, true},
      {"lowered", [](execution::ExecutorOptions& o) { o.touchdown_lowering = 0.003; }, false},
      {"lowstart", [](execution::ExecutorOptions& o) { o.start_offset = dynamics::ApexState{0.0, -0.6, 0.0}; }, false},
  };
  int written = 0;
  for (const io::Json& c : cases["cases"]) {
    const std::string name = c["name"].get<std::string>();
    bool wanted = argc == 2;
    for (int a = 2; a < argc; ++a) wanted = wanted || name.find(argv[a]) != std::string::npos;
    if (!wanted) continue;
    const std::string request = reg + "/" + c["request"].get<std::string>();
    const planner::PlanRequest r = io::readPlanRequest(io::readRequestFile(request),
                                                       std::filesystem::path(request).parent_path().string());
    const planner::Plan plan = planner::plan(r);
    // The executor gets the plan as the CLI and the regression test give it: through its document.
    const io::PlanDocument doc = io::planFromJson(io::planToJson(plan, r, io::PlanModel{"model", "model.json"}));
    const multibody::Robot robot = io::loadModelFile(reg + "/" + c["model"].get<std::string>());
    const terrain::Terrain t(r.terrain);
    const bool guo = robot.model.numLinks() == 4;
    for (const Variant& v : variants) {
      if (guo && !v.guo) continue;
      execution::ExecutorOptions o;
      for (const auto& f : terrain::segment(t).forbidden) o.forbidden.push_back({f.from, f.to});  // as the CLI
      v.set(o);
      Dump d(out + "/" + name + "." + v.name + ".txt");
      d.str("plan", std::string(planner::toString(plan.status)));
      d.num("plan_steps", static_cast<double>(doc.steps.size()));
      const dynamics::SlipParams& sp = doc.slip;
      d.num("slip.g", sp.g());
      d.num("slip.mass", sp.mass());
      d.num("slip.k_over_m", sp.kOverM());
      d.num("slip.l_k0", sp.lK0());
      d.num("slip.l_act0", sp.lAct0());
      auto bounds = [&](const std::string& k, const dynamics::SlipSpec& spec) {
        for (const dynamics::SlipBound b : dynamics::kSlipBounds) {
          d.num(k + "." + std::string(dynamics::toString(b)) + ".min", dynamics::boundOf(spec, b).min);
          d.num(k + "." + std::string(dynamics::toString(b)) + ".max", dynamics::boundOf(spec, b).max);
        }
      };
      bounds("slip", sp.spec());
      // The model's planning envelope (the codec's slipForModel) on its own.
      const dynamics::SlipSpec env = io::slipForModel(robot);
      d.num("envelope.g", env.g);
      d.num("envelope.mass", env.mass);
      d.num("envelope.k_over_m", env.k_over_m);
      d.num("envelope.l_k0", env.l_k0);
      d.num("envelope.l_act0", env.l_act0);
      bounds("envelope", env);
      for (std::size_t i = 0; i < doc.steps.size(); ++i) d.jump("plan[" + std::to_string(i) + "]", doc.steps[i]);
      if (doc.steps.empty()) continue;
      try {
        d.result(execution::executePlan(robot, t, doc.slip, doc.steps, o));
      } catch (const std::exception& e) {
        d.str("threw", e.what());
      }
      if (robot.model.numLinks() == 5 && std::string(v.name) == "base") {
        std::vector<execution::garofalo5::RunSample> tr;
        d.result(execution::garofalo5::executeRun(robot, t, doc.slip, doc.steps, o, execution::garofalo5::RunPostures{}, &tr));
        d.trace(tr);
      }
      ++written;
      std::fprintf(stderr, "%s.%s\n", name.c_str(), v.name);
    }
  }
  std::fprintf(stderr, "%d dumps in %s\n", written, out.c_str());
  return written > 0 ? 0 : 1;
}
