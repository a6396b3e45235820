// Tests of the browser viewer's data (render/view_html.hpp) and of the figure it draws
// (multibody::figureSegments), each against an independent reading: the links' ends against the
// model's named points at the links' tips (points are placed by their own coordinates, links
// by their lengths), the sole against the heel and toe points, the frames against the
// trajectory rows they came from. The page itself is tested in a browser
// (tests/app/view/view_browser_test.py).

#include <gtest/gtest.h>

#include <slipstep/common/field_error.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/render/view_html.hpp>

#include <cmath>
#include <random>
#include <string>

namespace io = slipstep::io;
namespace mb = slipstep::multibody;
using slipstep::render::kMaxViewFrames;
using slipstep::render::viewData;
using slipstep::render::viewHtml;
using slipstep::render::ViewSources;

namespace {

const std::string kData = SLIPSTEP_DATA_DIR;

Eigen::VectorXd randomPosture(const mb::Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(m.nv());
  for (int k = 0; k < m.nv(); ++k) q[k] = u(rng);
  return q;
}

void expectNear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& what) {
  EXPECT_NEAR(a.x(), b.x(), 1e-12) << what;
  EXPECT_NEAR(a.y(), b.y(), 1e-12) << what;
}

TEST(FigureSegments, LinkEndsAreTheModelsTipPoints) {
  // Each link ends at the named point its model file puts at the link's far end.
  struct Tip { const char* model; int link; const char* point; };
  const Tip tips[] = {{"tamaddoni3", 0, "knee"}, {"tamaddoni3", 1, "hip"},   {"tamaddoni3", 2, "head"},
                      {"guo4", 1, "knee"},       {"guo4", 2, "hip"},         {"guo4", 3, "head"},
                      {"garofalo5", 0, "head"},  {"garofalo5", 1, "knee_l"}, {"garofalo5", 2, "foot_l"},
                      {"garofalo5", 3, "knee_r"}, {"garofalo5", 4, "foot_r"}};
  std::mt19937 rng(7);
  for (const Tip& t : tips) {
    const mb::Robot robot = io::loadModelFile(kData + "/models/" + t.model + ".json");
    mb::Data data(robot.model);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = randomPosture(robot.model, rng);
      const mb::FigureSegments f = mb::figureSegments(robot, robot.model, data, q);
      ASSERT_EQ(f.links.size(), static_cast<std::size_t>(robot.model.numLinks()));
      mb::Data d2(robot.model);
      const Eigen::Vector2d tip = mb::pointPosition(robot.model, d2, q, robot.model.pointIndex(t.point));
      expectNear(f.links[static_cast<std::size_t>(t.link)].second, tip, std::string(t.model) + " link " + std::to_string(t.link));
    }
  }
}

TEST(FigureSegments, TheSoleRunsHeelToToe) {
  const mb::Robot robot = io::loadModelFile(kData + "/models/guo4.json");
  mb::Data data(robot.model), d2(robot.model);
  std::mt19937 rng(11);
  const Eigen::VectorXd q = randomPosture(robot.model, rng);
  const mb::FigureSegments f = mb::figureSegments(robot, robot.model, data, q);
  ASSERT_EQ(f.soles.size(), 1u);
  expectNear(f.soles[0].first, mb::pointPosition(robot.model, d2, q, robot.model.pointIndex("heel")), "heel");
  expectNear(f.soles[0].second, mb::pointPosition(robot.model, d2, q, robot.model.pointIndex("toe")), "toe");
  // The hoppers with a point foot have no sole.
  const mb::Robot t3 = io::loadModelFile(kData + "/models/tamaddoni3.json");
  mb::Data d3(t3.model);
  EXPECT_TRUE(mb::figureSegments(t3, t3.model, d3, Eigen::VectorXd::Zero(t3.model.nv())).soles.empty());
}

// A stored plan and report of the 3-link, and a trajectory of n rows made here: the model's
// columns, the robot swaying through postures, times 1 ms apart.
struct Inputs {
  mb::Robot robot;
  ViewSources src;
};

Inputs inputs(std::size_t n_rows) {
  Inputs in{io::loadModelFile(kData + "/models/tamaddoni3.json"), {}};
  const io::Json plan = io::readRequestFile(kData + "/regression/tamaddoni3_rough.plan.json");
  in.src.plan = io::planFromJson(plan);
  in.src.terrain = *in.src.plan.terrain;
  in.src.report = io::readRequestFile(kData + "/regression/tamaddoni3_rough.report.json");
  const std::vector<std::string> cols = io::trajectoryColumns(in.robot.model);
  io::Json rows = io::Json::array();
  const int nq = in.robot.model.nv();
  for (std::size_t i = 0; i < n_rows; ++i) {
    io::Json r = io::Json::array({1e-3 * static_cast<double>(i), static_cast<int>(i * 3 / n_rows), "flight"});
    for (std::size_t c = 3; c < cols.size(); ++c)
      r.push_back(c < 3 + static_cast<std::size_t>(nq) ? 0.3 * std::sin(1e-3 * static_cast<double>(i) + static_cast<double>(c)) : 0.0);
    rows.push_back(std::move(r));
  }
  in.src.trajectory = io::Json{{"format", "slipstep.trajectory/1"}, {"model", in.robot.name}, {"dt", 1e-3},
                               {"columns", cols}, {"rows", std::move(rows)}};
  in.src.robot = &in.robot;
  return in;
}

TEST(ViewData, FramesAreTheTrajectorysRowsDrawn) {
  Inputs in = inputs(300);
  const io::Json d = viewData(in.src);
  EXPECT_EQ(d["format"], "slipstep.view/1");
  EXPECT_EQ(d["kind"], "execution");
  const io::Json& rows = (*in.src.trajectory)["rows"];
  ASSERT_EQ(d["frames"]["t"].size(), rows.size());
  mb::Data data(in.robot.model);
  for (std::size_t i : {std::size_t{0}, std::size_t{137}, std::size_t{299}}) {
    Eigen::VectorXd q(in.robot.model.nv());
    for (int k = 0; k < q.size(); ++k) q[k] = rows[i][3 + static_cast<std::size_t>(k)].get<double>();
    // The root at the row's base position, each link's far end at its tip point.
    EXPECT_DOUBLE_EQ(d["frames"]["links"][i][0][0].get<double>(), q[0]);
    EXPECT_DOUBLE_EQ(d["frames"]["links"][i][0][1].get<double>(), q[1]);
    const Eigen::Vector2d head = mb::pointPosition(in.robot.model, data, q, in.robot.model.pointIndex("head"));
    EXPECT_NEAR(d["frames"]["links"][i][2][2].get<double>(), head.x(), 1e-12);
    EXPECT_NEAR(d["frames"]["links"][i][2][3].get<double>(), head.y(), 1e-12);
    EXPECT_EQ(d["frames"]["t"][i], rows[i][0]);
  }
  // The report's steps, the first bad step and the tolerances the executors use.
  EXPECT_EQ(d["execution"]["steps"].size(), (*in.src.report)["steps"].size());
  EXPECT_EQ(d["execution"]["first_bad_step"], (*in.src.report)["first_bad_step"]);
  EXPECT_DOUBLE_EQ(d["execution"]["tolerance"]["foothold_rel_l0"].get<double>(), 0.02);
  EXPECT_EQ(d["robot"]["links"][0]["role"], "body");
}

TEST(ViewData, ALongTrajectoryIsThinnedEvenlyKeepingItsEnds) {
  const std::size_t n = 2 * kMaxViewFrames + 123;
  Inputs in = inputs(n);
  const io::Json d = viewData(in.src);
  const io::Json& t = d["frames"]["t"];
  ASSERT_LE(t.size(), kMaxViewFrames);
  ASSERT_GE(t.size(), kMaxViewFrames / 2);
  const io::Json& rows = (*in.src.trajectory)["rows"];
  EXPECT_EQ(t[0], rows[0][0]);
  EXPECT_EQ(t[t.size() - 1], rows[n - 1][0]);
  // Evenly: consecutive kept rows are `every` rows apart (the last gap may be shorter).
  const double every = std::round((t[1].get<double>() - t[0].get<double>()) / 1e-3);
  for (std::size_t i = 1; i + 1 < t.size(); ++i)
    EXPECT_NEAR((t[i].get<double>() - t[i - 1].get<double>()) / 1e-3, every, 1e-6) << i;
}

TEST(ViewData, BipedLegsGetTheirSides) {
  const mb::Robot b = io::loadModelFile(kData + "/models/garofalo5.json");
  ViewSources src;
  src.plan = io::planFromJson(io::readRequestFile(kData + "/regression/garofalo5_flat.plan.json"));
  src.terrain = *src.plan.terrain;
  src.report = io::readRequestFile(kData + "/regression/garofalo5_flat.report.json");
  const std::vector<std::string> cols = io::trajectoryColumns(b.model);
  io::Json row = io::Json::array({0.0, 0, "flight"});
  for (std::size_t c = 3; c < cols.size(); ++c) row.push_back(0.0);
  src.trajectory = io::Json{{"format", "slipstep.trajectory/1"}, {"model", b.name}, {"dt", 0.01}, {"columns", cols},
                            {"rows", io::Json::array({row})}};
  src.robot = &b;
  const io::Json d = viewData(src);
  std::vector<std::string> roles;
  for (const auto& l : d["robot"]["links"]) roles.push_back(l["role"]);
  EXPECT_EQ(roles, (std::vector<std::string>{"body", "left", "left", "right", "right"}));
}

TEST(ViewData, AReportNeedsItsTrajectory) {
  Inputs in = inputs(10);
  in.src.trajectory.reset();
  try {
    (void)viewData(in.src);
    FAIL() << "no error";
  } catch (const slipstep::common::FieldError& e) {
    EXPECT_EQ(e.path(), "trajectory");
  }
}

TEST(ViewHtml, TheDataReadsBackAndCannotCloseItsElement) {
  Inputs in = inputs(20);
  in.src.title = "</script><!-- & \"quoted\"";
  const io::Json d = viewData(in.src);
  const std::string html = viewHtml(d);
  // The style, the page, the data and the script, in one file: two script elements.
  std::size_t closes = 0;
  for (std::size_t p = html.find("</script>"); p != std::string::npos; p = html.find("</script>", p + 1)) ++closes;
  EXPECT_EQ(closes, 2u);
  const std::string open = "<script type=\"application/json\" id=\"slipstep-data\">";
  const std::size_t a = html.find(open) + open.size(), b = html.find("</script>", a);
  EXPECT_EQ(io::Json::parse(html.substr(a, b - a)), d);
  EXPECT_NE(html.find("<title>&lt;/script&gt;&lt;!-- &amp; \"quoted\"</title>"), std::string::npos);
}

}  // namespace
