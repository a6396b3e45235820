// The JSON edge: requests are read with errors that name the field and the rule, and the
// step object has every field of the contract.
#include <cmath>
#include <limits>
#include <bit>
#include <cstdint>
#include <random>
#include <vector>
#include <string>

#include <gtest/gtest.h>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {
namespace {

std::string errorOf(const std::string& text) {
  try {
    JumpRequest r;
    readJumpRequest(Json::parse(text), r);
    (void)evaluate(r);
  } catch (const common::FieldError& e) {
    return e.what();
  }
  return "";
}

TEST(Codec, ReadsAFullRequest) {
  JumpRequest r;
  readJumpRequest(Json::parse(R"({"slip": {"k_over_m": 500, "l_k0": 0.5, "l_act0": 0.5,
      "actuator": {"min": -0.3}, "alpha_td": null, "t_stance": {"max": null}}, "apex": {"x": 0, "y": 1.4, "vx": 2},
      "alpha_td": 1.39, "foothold_height": 0.1, "l_to": 1.1})"), r);
  EXPECT_DOUBLE_EQ(r.slip.k_over_m, 500);
  // An absent end keeps the physical default's (actuator max = l_act0), a null bound or end is open,
  // an absent bound is the default (l_to = [l_k0, l0 + l_act0]; t_stance min a quarter half period).
  EXPECT_DOUBLE_EQ(r.slip.actuator.min, -0.3);
  EXPECT_DOUBLE_EQ(r.slip.actuator.max, 0.5 + 1e-9);  // l_act0 plus 1e-9 l0 of rounding slack
  EXPECT_FALSE(r.slip.alpha_td.isBounded());
  EXPECT_DOUBLE_EQ(r.slip.l_to.min, 0.5 - 1e-9);
  EXPECT_DOUBLE_EQ(r.slip.l_to.max, 1.5 + 1e-9);
  EXPECT_DOUBLE_EQ(r.slip.t_stance.min, 0.25 * std::numbers::pi / std::sqrt(500.0));
  EXPECT_TRUE(std::isinf(r.slip.t_stance.max));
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
    EXPECT_THROW(readJumpRequest(doc, r), common::FieldError);
    try { readJumpRequest(doc, r); } catch (const common::FieldError& e) {
      EXPECT_EQ(std::string(e.what()), "slip.k_over_m: must be a finite number");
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
  EXPECT_EQ(errorOf("{" + base + R"(, "l_to": 0})"), "l_to: must be in (0, 100] m (a leg length)");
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

// The service streams `jump` answers with writeStep; plans embed stepToJson's DOM. Both must
// be the same object, value for value and in the same order, for every kind of jump
// (symmetric, given alpha_to, given l_to, with and without the actuator range).
TEST(Codec, StreamedStepEqualsTheDomStep) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> y(1.1, 2.0), vx(0.5, 5.0), atd(1.0, 1.45), x(-50.0, 50.0),
      km(30.0, 800.0), h(-0.3, 0.3), ato(1.7, 2.1), lto(0.9, 1.1);
  int compared = 0;
  for (int i = 0; i < 3000; ++i) {
    JumpRequest r;
    r.slip = dynamics::SlipSpec{};  // open bounds: compare the writers on as many jumps as possible
    r.slip.k_over_m = km(rng);
    if (i % 2 == 0) r.slip = dynamics::withPhysicalDefaults(r.slip);  // and on bounded ones
    r.apex = {x(rng), y(rng), vx(rng)};
    r.alpha_td = atd(rng);
    r.foothold_height = h(rng);
    if (i % 3 == 1) {
      r.has_alpha_to = true;
      r.alpha_to = ato(rng);
    } else if (i % 3 == 2) {
      r.has_l_to = true;
      r.l_to = lto(rng);
    }
    const dynamics::Jump j = evaluate(r);
    // The whole jump result (slip echo, the open-bounds message, infeasible statuses too).
    {
      const dynamics::SlipParams p(r.slip);
      std::string text;
      JsonWriter w(text);
      writeJumpResult(w, p, j);
      const Json res = Json::parse(text);
      ASSERT_EQ(res.dump(), jumpResultToJson(p, j).dump());  // same members, values, order
      EXPECT_EQ(res.contains("message"), i % 2 == 1) << text;  // open bounds are said, closed ones not
      EXPECT_EQ(dynamics::SlipParams(readSlip(res["slip"], "slip")).spec().t_stance.max, p.stanceTimeBounds().max);
    }
    if (!j.ok()) continue;
    std::string text;
    JsonWriter w(text);
    writeStep(w, j);
    w.endObject();
    const Json streamed = Json::parse(text);
    const Json dom = stepToJson(j);
    ASSERT_EQ(streamed, dom) << text;
    // Same member order too (ordered_json compares order-sensitively; dump to be explicit).
    ASSERT_EQ(streamed.dump(), dom.dump());
    ++compared;
  }
  EXPECT_GT(compared, 1000);  // half the requests are bounded, and fewer of those feasible: still not vacuous
}

TEST(Codec, WriterNumbersReadBackExactlyAndNonFiniteIsNull) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::uint64_t> bits;
  std::string text;
  JsonWriter w(text);
  w.beginObject();
  std::vector<double> values = {0.0, -0.0, 1.0, 2.0, -3.0, 1e300, -1e-300, 5e-324, 0.1, 1.0 / 3.0};
  for (int i = 0; i < 2000; ++i) {
    const double v = std::bit_cast<double>(bits(rng));
    if (std::isfinite(v)) values.push_back(v);
  }
  for (std::size_t i = 0; i < values.size(); ++i) w.field("v" + std::to_string(i), values[i]);
  w.field("nan", std::numeric_limits<double>::quiet_NaN());
  w.field("inf", -std::numeric_limits<double>::infinity());
  w.endObject();
  const Json j = Json::parse(text);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const Json& e = j["v" + std::to_string(i)];
    ASSERT_TRUE(e.is_number_float()) << e.dump();  // "2.0", never the integer "2"
    ASSERT_EQ(e.get<double>(), values[i]);
  }
  EXPECT_TRUE(j["nan"].is_null());
  EXPECT_TRUE(j["inf"].is_null());
}

TEST(Codec, WriterSeparatesMembersAndNestedContainers) {
  std::string text;
  JsonWriter w(text);
  w.beginObject().key("a").beginObject().endObject().field("b", 1.5).key("c").beginObject();
  w.field("d", 2.0).key("e").plainString("x").endObject().key("f").raw("[1,2]").endObject();
  EXPECT_EQ(text, R"({"a":{},"b":1.5,"c":{"d":2.0,"e":"x"},"f":[1,2]})");
  const Json parsed = Json::parse(text);
  EXPECT_TRUE(parsed.is_object());
}

}  // namespace
}  // namespace slipstep::io
