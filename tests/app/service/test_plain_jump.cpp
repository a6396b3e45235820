// The service's fast jump path (app/service/plain_jump.hpp, io::readPlainJumpRequest) against
// the general path it shortcuts: for every line, the service with the fast path answers with
// exactly the bytes of the service without it (ServiceLimits::plain_jump = 0). The lines are
// the stored jump request and variants of it that the fast reader takes (key order, spacing,
// number spellings, ids, comments, open bounds, alpha_to and l_to, a repeated or changed slip)
// and many it must hand back (every prefix, every one-byte deletion, seeded random mutations,
// errors of every field, infeasible jumps). Each group also counts how many lines the fast
// reader took, so that a reader that took nothing would fail rather than pass vacuously.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <slipstep/io/json_codec.hpp>

#include "service/plain_jump.hpp"
#include "service/rpc_service.hpp"

namespace {

using OJson = nlohmann::ordered_json;
namespace app = slipstep::app;
namespace io = slipstep::io;

OJson storedJumpParams() {
  std::ifstream in(std::string(SLIPSTEP_DATA_DIR) + "/requests/jump_fig3.json");
  OJson j = OJson::parse(in);
  return j;
}

std::string line(const OJson& params, const OJson& id) {
  OJson r = OJson::object();
  r["jsonrpc"] = "2.0";
  r["id"] = id;
  r["method"] = "jump";
  r["params"] = params;
  return r.dump();
}

// Two services, one without the fast path; every line goes to both.
class Pair {
 public:
  explicit Pair(int max_depth = 64)
      : fast_(options(true, max_depth), [this](const std::string& l) { fast_out_.push_back(l); }),
        general_(options(false, max_depth), [this](const std::string& l) { general_out_.push_back(l); }) {}

  // Sends `l` to both and expects the same answers; returns whether the fast reader took it.
  bool check(const std::string& l) {
    fast_out_.clear();
    general_out_.clear();
    fast_.handleLine(std::string_view(l));
    general_.handleLine(std::string_view(l));
    EXPECT_EQ(fast_out_, general_out_) << "line: " << l;
    app::PlainJump pj;
    const bool taken = app::readPlainJump(l, pj);
    if (taken) ++taken_;
    ++lines_;
    return taken;
  }
  int taken() const { return taken_; }
  int lines() const { return lines_; }

 private:
  static app::ServiceOptions options(bool fast, int max_depth) {
    app::ServiceOptions o;
    o.workers = 0;  // everything answered in handleLine
    o.limits.max_depth = max_depth;
    if (!fast) o.limits.plain_jump = 0;
    return o;
  }
  std::vector<std::string> fast_out_, general_out_;
  app::RpcService fast_, general_;
  int taken_ = 0, lines_ = 0;
};

void expectSameRequest(const io::JumpRequest& a, const io::JumpRequest& b) {
  EXPECT_EQ(a.slip.g, b.slip.g);
  EXPECT_EQ(a.slip.mass, b.slip.mass);
  EXPECT_EQ(a.slip.k_over_m, b.slip.k_over_m);
  EXPECT_EQ(a.slip.l_k0, b.slip.l_k0);
  EXPECT_EQ(a.slip.l_act0, b.slip.l_act0);
  for (slipstep::dynamics::SlipBound s : slipstep::dynamics::kSlipBounds) {
    EXPECT_EQ(slipstep::dynamics::boundOf(a.slip, s).min, slipstep::dynamics::boundOf(b.slip, s).min);
    EXPECT_EQ(slipstep::dynamics::boundOf(a.slip, s).max, slipstep::dynamics::boundOf(b.slip, s).max);
  }
  EXPECT_EQ(a.apex.x, b.apex.x);
  EXPECT_EQ(a.apex.y, b.apex.y);
  EXPECT_EQ(a.apex.vx, b.apex.vx);
  EXPECT_EQ(a.alpha_td, b.alpha_td);
  EXPECT_EQ(a.foothold_height, b.foothold_height);
  EXPECT_EQ(a.has_alpha_to, b.has_alpha_to);
  EXPECT_EQ(a.has_l_to, b.has_l_to);
  EXPECT_EQ(a.alpha_to, b.alpha_to);
  EXPECT_EQ(a.l_to, b.l_to);
}

// ============================================================== what the fast reader reads ==

TEST(PlainJump, ReadsTheStoredRequestAsTheGeneralReaderDoes) {
  const OJson params = storedJumpParams();
  const std::string l = line(params, 7);
  app::PlainJump pj;
  ASSERT_TRUE(app::readPlainJump(l, pj));
  EXPECT_EQ(pj.id, "7");
  io::JumpRequest general;
  io::readJumpRequest(params, general);
  expectSameRequest(pj.request, general);

  // With a memo: the first read fills it, the second takes the slip from it.
  io::PlainSlipMemo memo;
  for (int pass = 0; pass < 2; ++pass) {
    app::PlainJump again;
    ASSERT_TRUE(app::readPlainJump(l, again, &memo)) << "pass " << pass;
    EXPECT_TRUE(memo.used);
    expectSameRequest(again.request, general);
  }
  EXPECT_EQ(memo.text, params["slip"].dump());
  // A request without a slip does not use the memo, and reads the physical defaults.
  OJson bare = params;
  bare.erase("slip");
  app::PlainJump defaults;
  ASSERT_TRUE(app::readPlainJump(line(bare, 8), defaults, &memo));
  EXPECT_FALSE(memo.used);
  io::JumpRequest general_defaults;
  io::readJumpRequest(bare, general_defaults);
  expectSameRequest(defaults.request, general_defaults);
}

TEST(PlainJump, HandsBackWhatItDoesNotTake) {
  const OJson params = storedJumpParams();
  app::PlainJump pj;
  OJson r = OJson::parse(line(params, 1));
  r["method"] = "plan";
  EXPECT_FALSE(app::readPlainJump(r.dump(), pj));
  r = OJson::parse(line(params, 1));
  r.erase("id");  // a notification
  EXPECT_FALSE(app::readPlainJump(r.dump(), pj));
  r = OJson::parse(line(params, 1));
  r["id"] = nullptr;
  EXPECT_FALSE(app::readPlainJump(r.dump(), pj));
  r["id"] = 1234567890123456;  // 16 digits
  EXPECT_FALSE(app::readPlainJump(r.dump(), pj));
  r["id"] = "caf\u00e9";  // not plain ASCII
  EXPECT_FALSE(app::readPlainJump(r.dump(), pj));
  r["id"] = 1;
  r["params"]["progress_token"] = "t";
  EXPECT_FALSE(app::readPlainJump(r.dump(), pj));
  r["params"].erase("progress_token");
  r["params"]["alpha_td"] = 2.0;  // outside (0, pi/2): the general path names it
  EXPECT_FALSE(app::readPlainJump(r.dump(), pj));
  EXPECT_FALSE(app::readPlainJump("[" + line(params, 1) + "]", pj));  // a batch
  EXPECT_FALSE(app::readPlainJump(line(params, 1) + " x", pj));
}

// ======================================================== the same answers, line by line ==

TEST(PlainJump, VariantsItTakesAreAnsweredAsTheGeneralPathAnswers) {
  Pair pair;
  const OJson params = storedJumpParams();
  std::vector<std::string> lines;
  lines.push_back(line(params, 1));
  lines.push_back(line(params, -42));
  lines.push_back(line(params, 0));
  lines.push_back(line(params, 999999999999999));
  lines.push_back(line(params, "a plain id/with:punctuation {}[],"));
  lines.push_back(line(params, ""));
  lines.push_back(OJson::parse(line(params, 2)).dump(2));  // spread over lines... as one line:
  for (char& c : lines.back())
    if (c == '\n') c = ' ';
  // Members in another order.
  lines.push_back("{\"params\":" + params.dump() + ",\"method\":\"jump\",\"id\":3,\"jsonrpc\":\"2.0\"}");
  lines.push_back("\t{ \"id\" : 4 , \"jsonrpc\" : \"2.0\" , \"method\" : \"jump\" , \"params\" : " + params.dump(1) + " }\r");
  for (char& c : lines.back())
    if (c == '\n') c = '\t';
  // Number spellings that are one double.
  OJson p = params;
  p["slip"]["mass"] = 80;
  p["apex"]["y"] = 1.4;
  lines.push_back(line(p, 5));
  std::string spelled = line(p, 6);
  const auto at = spelled.find("\"mass\":80");
  ASSERT_NE(at, std::string::npos);
  for (const char* m : {"8e1", "8.0E+1", "800e-1", "80.000000000000000001", "0.8e2"})
    lines.push_back(std::string(spelled).replace(at, 9, std::string("\"mass\":") + m));
  // Comments where the contract allows them, open bounds, an open end, alpha_to, l_to, no
  // slip, foothold height.
  p = params;
  p["apex"]["_note"] = "a comment";
  p["slip"]["alpha_td"]["_why"] = "kept";
  lines.push_back(line(p, 7));
  p = params;
  p["slip"]["actuator"] = nullptr;
  lines.push_back(line(p, 8));
  p = params;
  p["slip"]["l_to"]["max"] = nullptr;
  lines.push_back(line(p, 9));
  p = params;
  p["slip"].erase("t_stance");
  p["slip"]["l_to"].erase("min");
  lines.push_back(line(p, 10));
  p = params;
  p["alpha_to"] = 1.7;
  lines.push_back(line(p, 11));
  p = params;
  p["l_to"] = 1.02;
  lines.push_back(line(p, 12));
  p = params;
  p.erase("slip");
  lines.push_back(line(p, 13));
  p = params;
  p["foothold_height"] = -0.05;
  lines.push_back(line(p, 14));
  // A slip repeated, changed by one digit, and back: the memo must follow.
  p = params;
  p["slip"]["k_over_m"] = 501;
  lines.push_back(line(params, 15));
  lines.push_back(line(p, 16));
  lines.push_back(line(params, 17));
  lines.push_back(line(params, 18));
  for (const std::string& l : lines) EXPECT_TRUE(pair.check(l)) << "not taken: " << l;
  EXPECT_EQ(pair.taken(), static_cast<int>(lines.size()));
}

TEST(PlainJump, LinesItHandsBackAreAnsweredAsBefore) {
  Pair pair;
  const OJson params = storedJumpParams();
  std::vector<std::string> lines;
  auto with = [&](const char* path_a, const char* path_b, const OJson& v) {
    OJson p = params;
    if (path_b) p[path_a][path_b] = v;
    else p[path_a] = v;
    return line(p, 1);
  };
  // Errors of every field, and an infeasible jump (its answer is a status, not an error).
  lines.push_back(with("apex", "vx", -1.0));
  lines.push_back(with("apex", "y", 2e4));
  lines.push_back(with("apex", "x", "0"));
  lines.push_back(with("alpha_td", nullptr, 0.0));
  lines.push_back(with("foothold_height", nullptr, 2e4));
  lines.push_back(with("alpha_to", nullptr, 4.0));
  lines.push_back(with("l_to", nullptr, 0.0));
  lines.push_back(with("slip", "mass", -80));
  lines.push_back(with("slip", "g", nullptr));
  lines.push_back(with("slip", "actuator", OJson{{"min", 1.0}, {"max", -1.0}}));
  lines.push_back(with("slip", "alpha_td", OJson{{"min", 2.0}, {"max", 3.0}}));
  lines.push_back(with("slip", "spring", 1.0));
  lines.push_back(with("apex", "z", 1.0));
  lines.push_back(with("alpha_td", nullptr, 0.2));  // infeasible: flat, shallow
  OJson both = params;
  both["alpha_to"] = 1.7;
  both["l_to"] = 1.0;
  lines.push_back(line(both, 2));
  OJson no_apex = params;
  no_apex.erase("apex");
  lines.push_back(line(no_apex, 3));
  const std::string base = line(params, 4);
  // Duplicate keys at every level, escapes, true, an array.
  lines.push_back(std::string(base).insert(1, "\"id\":5,"));
  lines.push_back(std::string(base).replace(base.find("\"g\":"), 4, "\"g\":9.81,\"g\":"));
  lines.push_back(std::string(base).replace(base.find("\"jump\""), 6, "\"ju\\u006dp\""));
  lines.push_back(std::string(base).replace(base.find("\"foothold_height\":0.0"), 21, "\"foothold_height\":true"));
  lines.push_back(std::string(base).replace(base.find("\"foothold_height\":0.0"), 21, "\"foothold_height\":[0]"));
  lines.push_back(std::string(base).replace(base.find("\"foothold_height\":0.0"), 21, "\"foothold_height\":1e400"));
  lines.push_back(std::string(base).replace(base.find("\"foothold_height\":0.0"), 21, "\"foothold_height\":-0"));
  lines.push_back(std::string(base).replace(base.find("\"foothold_height\":0.0"), 21, "\"foothold_height\":01"));
  // Every prefix and every one-byte deletion of the stored request.
  for (std::size_t n = 0; n < base.size(); ++n) lines.push_back(base.substr(0, n));
  for (std::size_t n = 0; n < base.size(); ++n) lines.push_back(std::string(base).erase(n, 1));
  int taken = 0;
  for (const std::string& l : lines) taken += pair.check(l) ? 1 : 0;
  // Deleting a byte of a number or of whitespace-free JSON can leave a valid jump (1.4 -> 14,
  // a digit of an id): those the fast reader may take; all the rest it must hand back.
  EXPECT_LT(taken, static_cast<int>(lines.size()) / 4);
}

TEST(PlainJump, ADepthLimitBelowTheJumpsNestingIsHonoured) {
  // `serve --max-depth 2` refuses a jump's apex object, 3 its slip's bound objects: the fast
  // path must not answer them (it reads nesting 4 deep without counting).
  const OJson params = storedJumpParams();
  OJson bare = params;
  bare.erase("slip");
  for (int depth : {2, 3, 4, 64}) {
    Pair pair(depth);
    pair.check(line(params, 1));
    pair.check(line(bare, 2));
  }
}

TEST(PlainJump, RandomMutationsAreAnsweredAsBefore) {
  Pair pair;
  const OJson params = storedJumpParams();
  const std::string base = line(params, 1);
  std::mt19937_64 rng(20261224);
  const std::string alphabet = "{}[]:,\"\\ 0123456789.eE+-nulltruefalsexyz_\x01\xc3\xa9";
  std::uniform_int_distribution<int> pick(0, static_cast<int>(alphabet.size()) - 1);
  for (int n = 0; n < 20000; ++n) {
    std::string l = base;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % l.size();
      switch (rng() % 3) {
        case 0: l[at] = alphabet[static_cast<std::size_t>(pick(rng))]; break;
        case 1: l.insert(at, 1, alphabet[static_cast<std::size_t>(pick(rng))]); break;
        default: l.erase(at, 1); break;
      }
    }
    pair.check(l);
  }
  EXPECT_GT(pair.taken(), 100) << "some mutations (a digit changed) are still valid jumps";
}

TEST(PlainJump, NumbersReadAsTheGeneralParserReadsThem) {
  // Random doubles written with 1 to 17 significant digits, as decimals and with exponents,
  // in every numeric field: from_chars and the general parser's strtod agree to the bit.
  Pair pair;
  const OJson params = storedJumpParams();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  struct Field {
    const char* object;
    const char* key;
    double lo, hi;
  };
  const Field fields[] = {{"apex", "y", 1.2, 1.6}, {"apex", "vx", 1.5, 2.5}, {"apex", "x", -5, 5},
                          {nullptr, "alpha_td", 1.2, 1.45}, {nullptr, "foothold_height", -0.1, 0.1},
                          {"slip", "k_over_m", 300, 700}, {"slip", "mass", 1, 200}, {"slip", "g", 9, 10}};
  for (int n = 0; n < 2000; ++n) {
    const Field& f = fields[static_cast<std::size_t>(n) % std::size(fields)];
    const double v = f.lo + (f.hi - f.lo) * unit(rng);
    char text[64];
    const int digits = 1 + static_cast<int>(rng() % 17);
    std::snprintf(text, sizeof text, n % 2 ? "%.*e" : "%.*g", digits, v);
    const std::string base = line(params, n);
    const std::string key = std::string("\"") + f.key + "\":";
    std::size_t at = f.object ? base.find(key, base.find(std::string("\"") + f.object + "\":")) : base.rfind(key);
    ASSERT_NE(at, std::string::npos);
    at += key.size();
    const std::size_t end = base.find_first_of(",}", at);
    pair.check(std::string(base).replace(at, end - at, text));
  }
  EXPECT_GT(pair.taken(), 1000);
}

}  // namespace
