// The JSON edge: requests are read with errors that name the field and the rule, and the
// step object has every field of the contract.
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "json_codec.hpp"

namespace slipstep::server {
namespace {

std::string errorOf(const std::string& text) {
  try {
    JumpRequest r;
    readJumpRequest(Json::parse(text), r);
    (void)evaluate(r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Codec, ReadsAFullRequest) {
  JumpRequest r;
  readJumpRequest(Json::parse(R"({"slip": {"k_over_m": 500, "l_k0": 0.5, "l_act0": 0.5,
      "actuator": {"min": -0.3}}, "apex": {"x": 0, "y": 1.4, "vx": 2}, "alpha_td": 1.39,
      "foothold_height": 0.1, "l_to": 1.1})"), r);
  EXPECT_DOUBLE_EQ(r.slip.k_over_m, 500);
  EXPECT_DOUBLE_EQ(r.slip.actuator.min, -0.3);
  EXPECT_TRUE(std::isinf(r.slip.actuator.max));
  EXPECT_DOUBLE_EQ(r.apex.y, 1.4);
  EXPECT_DOUBLE_EQ(r.foothold_height, 0.1);
  EXPECT_TRUE(r.has_l_to);
  EXPECT_FALSE(r.has_alpha_to);
}

TEST(Codec, ErrorsNameTheFieldAndTheRule) {
  const std::string base = R"("apex": {"x": 0, "y": 1.4, "vx": 2}, "alpha_td": 1.2)";
  EXPECT_EQ(errorOf("[1, 2]"), "(document): must be a JSON object");
  EXPECT_EQ(errorOf(R"({"slip": {"k_over_m": "stiff"}, )" + base + "}"),
            "slip.k_over_m: must be a number");
  EXPECT_EQ(errorOf(R"({"slip": {"k_over_m": -3}, )" + base + "}"), "slip.k_over_m: must be > 0");
  // Not reachable from JSON text (the parser refuses it), but from a built document.
  {
    Json doc = Json::parse("{" + base + "}");
    doc["slip"] = {{"k_over_m", std::numeric_limits<double>::infinity()}};
    JumpRequest r;
    EXPECT_THROW(readJumpRequest(doc, r), InputError);
    try { readJumpRequest(doc, r); } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), "slip.k_over_m: must be finite");
    }
  }
  EXPECT_EQ(errorOf(R"({"slip": {"actuator": {"min": 1, "max": 0}}, )" + base + "}"),
            "slip.actuator: min must be <= max");
  EXPECT_EQ(errorOf(R"({"apex": {"x": 0, "y": 1.4}, "alpha_td": 1.2})"), "apex.vx: is required");
  EXPECT_EQ(errorOf(R"({"apex": {"x": 0, "y": 1.4, "vx": -1}, "alpha_td": 1.2})"),
            "apex.vx: must be > 0 (forward motion)");
  EXPECT_EQ(errorOf(R"({"apex": {"x": 0, "y": 1.4, "vx": 2}, "alpha_td": 2.0})"),
            "alpha_td: must be in (0, pi/2) rad");
  EXPECT_EQ(errorOf("{" + base + R"(, "alpha_to": 2, "l_to": 1})"),
            "alpha_to: give alpha_to or l_to, not both");
  EXPECT_EQ(errorOf("{" + base + R"(, "l_to": 0})"), "l_to: must be > 0 (a leg length)");
  EXPECT_EQ(errorOf("{" + base + R"(, "foothold_height": true})"),
            "foothold_height: must be a number");
}

TEST(Codec, StepObjectHasEveryContractField) {
  JumpRequest r;
  readJumpRequest(Json::parse(R"({"slip": {"k_over_m": 500}, "apex": {"x": 0, "y": 1.4, "vx": 2},
      "alpha_td": 1.3962634015954636})"), r);
  const dynamics::Jump j = evaluate(r);
  ASSERT_TRUE(j.ok());
  const Json s = stepToJson(j);
  for (const char* k : {"apex", "alpha_td", "foothold", "touchdown", "alpha_to", "l_to",
                        "takeoff", "t_descent", "t_stance", "t_ascent", "actuator", "next_apex"})
    EXPECT_TRUE(s.contains(k)) << k;
  for (const char* k : {"x", "y", "vx", "vy"}) {
    EXPECT_TRUE(s["touchdown"].contains(k));
    EXPECT_TRUE(s["takeoff"].contains(k));
  }
  EXPECT_DOUBLE_EQ(s["foothold"]["x"].get<double>(), j.touchdown.foothold.x);
  EXPECT_LE(s["actuator"]["min"].get<double>(), s["actuator"]["max"].get<double>());
  // Round trip of the apex through the reader.
  const dynamics::ApexState a = readApex(s["next_apex"], "next_apex");
  EXPECT_DOUBLE_EQ(a.x, j.next_apex.x);
}

}  // namespace
}  // namespace slipstep::server
