// hhc-verify eval: read named inputs from JSON, evaluate one kernel and its Jacobian (verify/eval.hpp).
#include "eval.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <vector>

#include "generated/kernels.hpp"

namespace hhc::verify {
namespace {

using json = nlohmann::ordered_json;
namespace hk = hhc::kernels;

// A key given twice in one object: nlohmann keeps the last silently, which would let a file say two
// things; refused instead (thrown from the parser callback, caught below).
struct DuplicateKey : std::runtime_error {
  explicit DuplicateKey(const std::string& path) : std::runtime_error(path) {}
};

std::string shown(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

EvalOutcome refuse(const std::string& msg) {
  EvalOutcome o;
  o.exit_code = 2;
  o.error = msg;
  return o;
}

}  // namespace

EvalOutcome eval_kernel_json(const std::string& kernel, const std::string& file, const std::string& text) {
  const auto* k = hk::find_kernel(kernel);
  if (!k) return refuse("unknown kernel '" + kernel + "' (see `hhc-verify list`)");
  json in;
  // One frame per open object or array: the keys seen so far and the key being read, so that a
  // duplicate is reported with its path (e.g. inputs.mu).
  struct Frame {
    std::set<std::string> keys;
    std::string key;
    bool array = false;
  };
  std::vector<Frame> frames;
  // The key path being read ("inputs.mu"), for messages about a value that cannot be read.
  const auto where = [&frames]() {
    std::string w;
    for (const auto& fr : frames) w += (w.empty() ? "" : ".") + (fr.array ? std::string("[]") : fr.key);
    return w;
  };
  const auto at_key = [&frames, &where]() {
    return frames.empty() || frames.back().key.empty() ? std::string() : " (at key '" + where() + "')";
  };
  try {
    const json::parser_callback_t cb = [&](int /*depth*/, json::parse_event_t ev, json& parsed) {
      switch (ev) {
        case json::parse_event_t::object_start:
        case json::parse_event_t::array_start:
          frames.push_back(Frame{{}, {}, ev == json::parse_event_t::array_start});
          break;
        case json::parse_event_t::key: {
          Frame& f = frames.back();
          f.key = parsed.get<std::string>();
          if (!f.keys.insert(f.key).second) throw DuplicateKey(where());
          break;
        }
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
          frames.pop_back();
          break;
        case json::parse_event_t::value:
          break;
      }
      return true;
    };
    in = json::parse(text, cb);
  } catch (const DuplicateKey& e) {
    return refuse(file + ": duplicate key '" + e.what() + "': expected each key once");
  } catch (const json::parse_error& e) {
    return refuse(file + ": malformed JSON" + at_key() + ": " + e.what());
  } catch (const json::exception& e) {  // e.g. a number that overflows a double (1e400)
    return refuse(file + ": JSON that cannot be represented" + at_key() + ": " + e.what());
  }
  if (in.is_object() && in.contains("inputs")) {
    for (const auto& [key, val] : in.items())
      if (key != "inputs") return refuse(file + ": unknown key '" + key + "' beside 'inputs'");
    in = json(in["inputs"]);
    if (!in.is_object()) return refuse(file + ": key 'inputs': expected a JSON object of named inputs");
  }
  if (!in.is_object()) return refuse(file + ": expected a JSON object of named inputs");
  std::vector<double> x(static_cast<std::size_t>(k->n_in));
  for (int i = 0; i < k->n_in; ++i) {
    const std::string n = k->in_names[i];
    if (!in.contains(n)) return refuse(file + ": missing key '" + n + "' (kernel " + kernel + " needs it)");
    if (!in[n].is_number()) return refuse(file + ": key '" + n + "': expected a number");
    x[static_cast<std::size_t>(i)] = in[n].get<double>();
    if (!std::isfinite(x[static_cast<std::size_t>(i)]))
      return refuse(file + ": key '" + n + "': expected a finite number");
  }
  for (const auto& [key, val] : in.items()) {
    bool known = false;
    for (int i = 0; i < k->n_in; ++i) known = known || key == k->in_names[i];
    if (!known) return refuse(file + ": unknown key '" + key + "' for kernel " + kernel);
  }
  std::vector<double> out(static_cast<std::size_t>(k->n_out)), jac(static_cast<std::size_t>(k->n_out * k->n_jac));
  k->fn(x.data(), out.data(), jac.data());
  // An output that is not finite (the inputs are outside the kernel's domain, e.g. a zero radius in
  // a denominator) would print as null: refused as bad input instead, naming the output.
  for (int i = 0; i < k->n_out; ++i)
    if (!std::isfinite(out[static_cast<std::size_t>(i)]))
      return refuse(file + ": the inputs are outside kernel " + kernel + "'s domain: output '" + k->out_names[i] +
                    "' is " + shown(out[static_cast<std::size_t>(i)]));
  for (int i = 0; i < k->n_out; ++i)
    for (int j = 0; j < k->n_jac; ++j)
      if (!std::isfinite(jac[static_cast<std::size_t>(i * k->n_jac + j)]))
        return refuse(file + ": the inputs are outside kernel " + kernel + "'s domain: Jacobian entry d " +
                      k->out_names[i] + " / d " + k->in_names[k->jac_cols[j]] + " is not finite");
  json r;
  r["kernel"] = k->name;
  r["outputs"] = json::object();
  for (int i = 0; i < k->n_out; ++i) r["outputs"][k->out_names[i]] = out[static_cast<std::size_t>(i)];
  r["jacobian"] = json::object();
  for (int i = 0; i < k->n_out; ++i) {
    json row = json::object();
    for (int j = 0; j < k->n_jac; ++j)
      row[k->in_names[k->jac_cols[j]]] = jac[static_cast<std::size_t>(i * k->n_jac + j)];
    r["jacobian"][k->out_names[i]] = row;
  }
  EvalOutcome o;
  o.exit_code = 0;
  o.output = r.dump(2) + "\n";
  return o;
}

}  // namespace hhc::verify
