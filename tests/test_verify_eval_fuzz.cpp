// In-process fuzzer of `hhc-verify eval`'s JSON reader (verify/eval.hpp; docs/fuzzing.md "The eval JSON
// fuzzer"). A seeded generator writes the input text of a random kernel with one fatal mutation (or
// none, or harmless ones) and knows the outcome it must have:
//   valid:   exit 0 and outputs/Jacobian bit-identical to calling the kernel at the same doubles, or
//            exit 2 "outside kernel ...'s domain" naming an output (finite inputs, non-finite results);
//   refused: exit 2, the message names the file and the key (or the duplicated key path);
//   damaged: text damage (truncation, a byte changed): exit 0 or 2, never anything else.
// Exit 1, an exception or a sanitizer report is a failure.
//   HHC_FUZZ_ITERATIONS (default 10000), HHC_FUZZ_SEED (default 20261217), HHC_FUZZ_VERBOSE=1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "eval.hpp"
#include "generated/kernels.hpp"

namespace {

namespace hk = hhc::kernels;

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

// A JSON text tree whose keys and scalars are raw tokens, so that duplicates, escapes and numbers
// that do not fit a double can be written.
struct Node {
  enum Kind { Raw, Object, Array } kind = Raw;
  std::string raw;
  std::vector<std::pair<std::string, Node>> members;  // Object: (raw key token, value); Array: values
};

Node raw(const std::string& s) {
  Node n;
  n.raw = s;
  return n;
}

void emit(const Node& n, std::string& out, const std::string& ws) {
  if (n.kind == Node::Raw) {
    out += n.raw;
    return;
  }
  out += n.kind == Node::Object ? "{" : "[";
  for (std::size_t i = 0; i < n.members.size(); ++i) {
    if (i) out += ",";
    out += ws;
    if (n.kind == Node::Object) out += n.members[i].first + ":" + (ws.empty() ? "" : " ");
    emit(n.members[i].second, out, ws);
  }
  out += ws + (n.kind == Node::Object ? "}" : "]");
}

std::string jstr(const std::string& s) { return "\"" + s + "\""; }

enum class Expect { Valid, Refused, Damaged };

struct Input {
  const hk::KernelInfo* k = nullptr;
  std::string text;
  Expect expect = Expect::Valid;
  std::string mention;  // Refused: a string the message must contain
  std::string what;     // the mutation, for the report
  std::vector<double> x;
};

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : r_(seed) {}

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(r_); }
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(r_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  template <class T>
  const T& choose(const std::vector<T>& v) {
    return v[pick(v.size())];
  }

  // A valid number token and its double: ordinary magnitudes mostly, limits sometimes.
  std::pair<std::string, double> number() {
    static const std::vector<std::string> limits = {
        "0", "-0", "-0.0", "1", "-1", "1e-300", "5e-324", "-5e-324", "2.2250738585072014e-308", "1e-400", "-1e-400",
        "0.1e-9999", "1e308", "-1e308", "1.7976931348623157e308", "-1.7976931348623157e308", "1E+308",
        "18446744073709551615", "18446744073709551616", "-9223372036854775808", "-9223372036854775809",
        "123456789012345678901234567890", "0.30000000000000004", "1e0", "1E-2", "9007199254740993"};
    std::string tok;
    if (chance(0.15)) {
      tok = choose(limits);
    } else {
      char buf[40];
      const double v = uniform(0.05, 1.5) * (chance(0.2) ? -1.0 : 1.0);
      std::snprintf(buf, sizeof buf, chance(0.5) ? "%.17g" : "%.4g", v);
      tok = buf;
    }
    return {tok, std::strtod(tok.c_str(), nullptr)};
  }

  Input make() {
    Input in;
    in.k = &hk::kernel(static_cast<int>(pick(static_cast<std::size_t>(hk::kernel_count()))));
    const auto& k = *in.k;
    Node inputs;
    inputs.kind = Node::Object;
    in.x.resize(static_cast<std::size_t>(k.n_in));
    for (int i = 0; i < k.n_in; ++i) {
      auto [tok, v] = number();
      in.x[static_cast<std::size_t>(i)] = v;
      // A key written with a \u escape is the same key once decoded (harmless).
      std::string key = k.in_names[i];
      if (chance(0.03) && !key.empty()) key = "\\u00" + hex(static_cast<unsigned char>(key[0])) + key.substr(1);
      inputs.members.emplace_back(jstr(key), raw(tok));
    }
    if (chance(0.3)) shuffle(inputs.members);
    const bool wrapped = chance(0.5);
    const std::string iname = [&] { return k.n_in ? std::string(k.in_names[pick(static_cast<std::size_t>(k.n_in))]) : std::string("x"); }();
    const auto find = [&](const std::string& name) -> std::size_t {
      for (std::size_t i = 0; i < inputs.members.size(); ++i)
        if (decoded(inputs.members[i].first) == name) return i;
      return 0;
    };
    std::string top_extra;
    // Valid inputs with probability 0.25 (0.0625 + 0.9375 x 0.20), every mutation class scaled by
    // 0.9375: with the 32 kernels of generated/ about half of the valid inputs leave a kernel's domain,
    // and the evaluated count must stay clear of its bound below (it sat at it with 0.20).
    const double u = chance(0.0625) ? 0.0 : uniform(0.0, 1.0);
    if (u < 0.20) {
      in.what = "valid";
    } else if (u < 0.30) {  // a number that does not fit a double, or a non-JSON literal
      static const std::vector<std::string> bad = {"1e309", "-1e309", "1e400", "-1e99999", "1.8e308", "1E+309",
                                                   "NaN", "nan", "Infinity", "-Infinity", "inf", "+1", "01",
                                                   ".5", "1.", "0x10", "1e", "--1", "1_000", "\"1\"", "true",
                                                   "null", "[]", "{}", "[1]", "{\"value\": 1}"};
      const std::string tok = choose(bad);
      inputs.members[find(iname)].second = raw(tok);
      in.what = "bad number " + tok;
      in.expect = Expect::Refused;
      in.mention = iname;
    } else if (u < 0.42) {  // a duplicate key inside the inputs (also through an escape)
      auto [tok, v] = number();
      (void)v;
      std::string key = iname;
      if (chance(0.3) && !key.empty()) key = "\\u00" + hex(static_cast<unsigned char>(key[0])) + key.substr(1);
      inputs.members.insert(inputs.members.begin() + static_cast<long>(pick(inputs.members.size() + 1)),
                            {jstr(key), raw(tok)});
      in.what = "duplicate input key";
      in.expect = Expect::Refused;
      in.mention = (wrapped ? "inputs." : "") + iname;
    } else if (u < 0.47 && wrapped) {  // a duplicate "inputs"
      top_extra = "dup_inputs";
      in.what = "duplicate inputs";
      in.expect = Expect::Refused;
      in.mention = "inputs";
    } else if (u < 0.60) {  // an extra key among the inputs
      static const std::vector<std::string> extra = {"bogus", "Mu", " mu", "mu ", "inputs", "", "\\u00e9", "x y",
                                                     "__proto__", "1"};
      std::string key = choose(extra);
      if (chance(0.3)) key = std::string(iname) + "_";
      if (chance(0.1)) key = upper(iname);
      bool clash = false;
      for (int i = 0; i < k.n_in; ++i) clash = clash || key == k.in_names[i];
      if (clash) key += "_x";
      inputs.members.insert(inputs.members.begin() + static_cast<long>(pick(inputs.members.size() + 1)),
                            {jstr(key), chance(0.8) ? raw("1") : nested()});
      in.what = "extra input key";
      in.expect = Expect::Refused;
      in.mention = decoded(jstr(key));
      if (key == "inputs" && !wrapped) in.mention = "inputs";  // {"inputs": 1, ...}: 'inputs' is named
    } else if (u < 0.68 && wrapped) {  // an extra key beside "inputs"
      top_extra = choose(std::vector<std::string>{"kernel", "outputs", "Inputs", "comment", "input"});
      in.what = "extra top-level key";
      in.expect = Expect::Refused;
      in.mention = top_extra;
    } else if (u < 0.74) {  // an extra level: the value of an input is an object or array
      inputs.members[find(iname)].second = nested();
      in.what = "nested value";
      in.expect = Expect::Refused;
      in.mention = iname;
    } else if (u < 0.80 && k.n_in > 0) {  // a missing input
      inputs.members.erase(inputs.members.begin() + static_cast<long>(find(iname)));
      in.what = "missing input";
      in.expect = Expect::Refused;
      in.mention = iname;
    } else if (u < 0.86) {  // the wrong shape at the top
      static const std::vector<std::string> shapes = {"",      " ",        "[]",   "[{}]", "1",          "\"x\"", "null",
                                                      "true", "{\"inputs\": []}", "{\"inputs\": null}",
                                                      "{\"inputs\": 3}", "\xef\xbb\xbf{}", "{", "}", "[",
                                                      std::string(200, '[') + std::string(200, ']'),
                                                      std::string(20000, '[')};
      const std::string s = choose(shapes);
      in.text = s;
      in.what = "shape " + s.substr(0, 20);
      in.expect = Expect::Refused;
      in.mention = "";  // the file name is always required
      return in;
    } else if (u < 0.88) {  // many extra keys (the first one is named)
      for (int i = 0; i < 300; ++i) inputs.members.emplace_back(jstr("extra" + std::to_string(i)), raw("0"));
      in.what = "300 extra keys";
      in.expect = Expect::Refused;
      in.mention = "extra0";
    } else {  // text damage
      in.expect = Expect::Damaged;
      in.what = "text damage";
    }
    Node top;
    if (wrapped) {
      top.kind = Node::Object;
      if (top_extra == "dup_inputs") top.members.emplace_back(jstr("inputs"), inputs);
      top.members.emplace_back(jstr("inputs"), inputs);
      if (!top_extra.empty() && top_extra != "dup_inputs")
        top.members.insert(top.members.begin() + static_cast<long>(pick(2)), {jstr(top_extra), raw("1")});
    } else {
      top = inputs;
    }
    emit(top, in.text, chance(0.5) ? "\n  " : "");
    if (chance(0.2)) in.text += "\n";
    if (in.expect == Expect::Damaged) {
      if (chance(0.5) && !in.text.empty()) {
        in.text.resize(pick(in.text.size()));
        in.what += " (truncated)";
      } else {
        static const std::string bytes = std::string("[]{}:,\"\\ \n\t0-.e") + '\0' + "\x7f\xff";
        const std::size_t at = pick(in.text.size() + 1);
        const char b = bytes[pick(bytes.size())];
        if (chance(0.5) && at < in.text.size())
          in.text[at] = b;
        else
          in.text.insert(in.text.begin() + static_cast<long>(at), b);
        in.what += " (byte)";
      }
    }
    return in;
  }

 private:
  static std::string hex(unsigned char c) {
    char buf[4];
    std::snprintf(buf, sizeof buf, "%02x", c);
    return buf;
  }
  static std::string upper(std::string s) {
    for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
  }
  // The key a raw token names (only the escapes this generator writes).
  static std::string decoded(const std::string& tok) {
    return nlohmann::json::parse(tok).get<std::string>();
  }
  Node nested() {
    Node n;
    n.kind = chance(0.5) ? Node::Object : Node::Array;
    if (n.kind == Node::Object) {
      Node inner;
      inner.kind = Node::Object;
      inner.members.emplace_back(jstr("b"), raw("1"));
      n.members.emplace_back(jstr("value"), chance(0.5) ? raw("1") : inner);
      if (chance(0.3)) n.members.emplace_back(jstr("value"), raw("2"));  // a duplicate one level down
    } else {
      n.members.emplace_back("", raw("1"));
    }
    return n;
  }
  void shuffle(std::vector<std::pair<std::string, Node>>& v) { std::shuffle(v.begin(), v.end(), r_); }

  std::mt19937_64 r_;
};

struct Counts {
  long tries = 0, accepted = 0, domain = 0, refused = 0, damaged_accepted = 0, damaged_refused = 0, failures = 0;
};

// Whether msg names key: an occurrence delimited by quotes or the dots of a key path.
bool names(const std::string& msg, const std::string& key) {
  const auto delim = [](char c) { return c == '\'' || c == '.'; };
  for (std::size_t p = msg.find(key); p != std::string::npos; p = msg.find(key, p + 1)) {
    const std::size_t e = p + key.size();
    if (p > 0 && delim(msg[p - 1]) && e < msg.size() && delim(msg[e])) return true;
  }
  return false;
}

// The mutation's class for the counts ("bad number 1e309" -> "bad number").
std::string category(const std::string& what) {
  if (what.rfind("bad number", 0) == 0) return "bad number";
  if (what.rfind("shape", 0) == 0) return "shape";
  return what;
}

// Checks one outcome against the generator's expectation; returns the problem or "".
std::string judge(const Input& in, const hhc::verify::EvalOutcome& o, const std::string& file, Counts& c) {
  if (o.exit_code != 0 && o.exit_code != 2) return "exit " + std::to_string(o.exit_code);
  if (o.exit_code == 2) {
    if (o.error.find(file) == std::string::npos) return "exit 2 without the file name: " + o.error;
    if (!o.output.empty()) return "exit 2 with output";
  }
  switch (in.expect) {
    case Expect::Valid: {
      if (o.exit_code == 2) {
        if (o.error.find("outside kernel") == std::string::npos) return "valid input refused: " + o.error;
        ++c.domain;
        return "";
      }
      // The printed numbers are the kernel's at the same doubles, bit for bit.
      std::vector<double> out(static_cast<std::size_t>(in.k->n_out)),
          jac(static_cast<std::size_t>(in.k->n_out * in.k->n_jac));
      in.k->fn(in.x.data(), out.data(), jac.data());
      const auto j = nlohmann::json::parse(o.output);
      for (int i = 0; i < in.k->n_out; ++i) {
        const auto& v = j.at("outputs").at(in.k->out_names[i]);
        if (!v.is_number() || v.get<double>() != out[static_cast<std::size_t>(i)])
          return std::string("output ") + in.k->out_names[i] + " differs from the kernel";
        for (int q = 0; q < in.k->n_jac; ++q) {
          const auto& d = j.at("jacobian").at(in.k->out_names[i]).at(in.k->in_names[in.k->jac_cols[q]]);
          if (!d.is_number() || d.get<double>() != jac[static_cast<std::size_t>(i * in.k->n_jac + q)])
            return std::string("Jacobian entry of ") + in.k->out_names[i] + " differs from the kernel";
        }
      }
      ++c.accepted;
      return "";
    }
    case Expect::Refused:
      if (o.exit_code != 2) return "accepted an input that must be refused";
      if (!in.mention.empty() && !names(o.error, in.mention))
        return "message does not name '" + in.mention + "': " + o.error;
      ++c.refused;
      return "";
    case Expect::Damaged:
      ++(o.exit_code == 0 ? c.damaged_accepted : c.damaged_refused);
      return "";
  }
  return "";
}

TEST(FuzzEval, MutatedJsonIsEvaluatedOrRefusedNamingTheKey) {
  const long n = env_long("HHC_FUZZ_ITERATIONS", 10000);
  const auto seed = static_cast<std::uint64_t>(env_long("HHC_FUZZ_SEED", 20261217));
  const bool verbose = env_long("HHC_FUZZ_VERBOSE", 0) != 0;
  Generator g(seed);
  Counts c;
  std::map<std::string, long> kinds;
  std::vector<std::string> failures;
  const std::string file = "fuzz_input.json";
  for (long i = 0; i < n; ++i) {
    const Input in = g.make();
    ++c.tries;
    ++kinds[category(in.what)];
    hhc::verify::EvalOutcome o;
    std::string problem;
    try {
      o = hhc::verify::eval_kernel_json(in.k->name, file, in.text);
      problem = judge(in, o, file, c);
    } catch (const std::exception& e) {
      problem = std::string("exception: ") + e.what();
    }
    if (verbose)
      std::printf("%ld %s [%s] exit %d %s\n", i, in.k->name, in.what.c_str(), o.exit_code, o.error.substr(0, 160).c_str());
    if (!problem.empty()) {
      ++c.failures;
      if (failures.size() < 25)
        failures.push_back(std::string(in.k->name) + " [" + in.what + "] " + problem + "\n    input: " +
                           in.text.substr(0, 300));
    }
  }
  std::printf("fuzz eval: seed %llu, %ld inputs, %ld evaluated, %ld refused by the kernel's domain, %ld refused "
              "(bad input), text damage %ld evaluated / %ld refused, %ld failures\n",
              static_cast<unsigned long long>(seed), c.tries, c.accepted, c.domain, c.refused, c.damaged_accepted,
              c.damaged_refused, c.failures);
  for (const auto& [k, v] : kinds) std::printf("  %-26s %ld\n", k.c_str(), v);
  for (const auto& f : failures) ADD_FAILURE() << f;
  EXPECT_EQ(c.failures, 0);
  // The generator must reach both outcomes in quantity (it is not degenerate).
  EXPECT_GT(c.accepted, n / 10);
  EXPECT_GT(c.refused, n / 3);
}

// The oracle's own check: refusals it must see, on fixed inputs.
TEST(FuzzEval, FixedCases) {
  const auto& k = hk::kernel(0);
  std::string ok = "{";
  for (int i = 0; i < k.n_in; ++i) ok += std::string(i ? "," : "") + "\"" + k.in_names[i] + "\": 0.5";
  ok += "}";
  EXPECT_EQ(hhc::verify::eval_kernel_json(k.name, "f.json", ok).exit_code, 0) << ok;
  const std::string first = k.in_names[0];
  const auto dup = hhc::verify::eval_kernel_json(k.name, "f.json", "{\"inputs\": " + ok.substr(0, ok.size() - 1) +
                                                                       ", \"" + first + "\": 1}}");
  EXPECT_EQ(dup.exit_code, 2);
  EXPECT_NE(dup.error.find("duplicate key 'inputs." + first + "'"), std::string::npos) << dup.error;
  const auto over = hhc::verify::eval_kernel_json(k.name, "f.json", "{\"" + first + "\": 1e400}");
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_NE(over.error.find("'" + first + "'"), std::string::npos) << over.error;
  const auto top = hhc::verify::eval_kernel_json(k.name, "f.json", "{\"inputs\": " + ok + ", \"kernel\": 1}");
  EXPECT_EQ(top.exit_code, 2);
  EXPECT_NE(top.error.find("'kernel'"), std::string::npos) << top.error;
  EXPECT_EQ(hhc::verify::eval_kernel_json("no_such_kernel", "f.json", ok).exit_code, 2);
}

}  // namespace
