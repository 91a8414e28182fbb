#include "hhc_derive/emit.hpp"

#include <cctype>
#include <fstream>
#include <kainjow/mustache.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "hhc_derive/model.hpp"
#include "hhc_derive/registry.hpp"

namespace hhc::derive {

namespace mst = kainjow::mustache;

KernelCode lower_program(const Program& p, const JacobianProgram& jp) {
  std::vector<std::string> names = p.inputs;
  ir::Graph g(names);
  for (std::size_t i = 0; i < p.inputs.size(); ++i) g.bind(S(p.inputs[i]), g.input(static_cast<int>(i)));
  for (const auto& st : p.stages) g.bind(st.sym, g.lower(st.expr));
  std::vector<int> out_roots;
  for (const auto& o : p.outputs) out_roots.push_back(g.lower(o.expr));
  KernelCode kc;
  kc.name = p.name;
  ir::Printer pr(g);
  ir::Listing load = pr.emit(out_roots, "  ");
  kc.load_lines = load.lines;
  kc.ops_load = load.ops;
  for (int r : out_roots) kc.out_refs.push_back(pr.ref(r));
  kc.ops_total = load.ops;
  if (p.with_jacobian) {
    for (const auto& st : jp.stages) g.bind(st.sym, g.lower(st.expr));
    std::vector<int> jroots;
    std::vector<int> flat;
    const std::size_t nj = p.jac_inputs.size();
    for (std::size_t i = 0; i < jp.jac.size(); ++i)
      for (std::size_t j = 0; j < nj; ++j) {
        const GiNaC::ex& e = jp.jac[i][j];
        if (e.is_zero()) continue;
        jroots.push_back(g.lower(e));
        flat.push_back(static_cast<int>(i * nj + j));
      }
    ir::Listing jl = pr.emit(jroots, "    ");
    kc.jac_lines = jl.lines;
    kc.ops_total.add += jl.ops.add;
    kc.ops_total.mul += jl.ops.mul;
    kc.ops_total.div += jl.ops.div;
    kc.ops_total.sqrt += jl.ops.sqrt;
    kc.ops_total.trig += jl.ops.trig;
    kc.ops_total.pow += jl.ops.pow;
    for (std::size_t k = 0; k < jroots.size(); ++k) kc.jac_refs.emplace_back(flat[k], pr.ref(jroots[k]));
    kc.n_jac_nonzero = static_cast<int>(jroots.size());
  }
  return kc;
}

namespace {

std::string read_template(const std::string& dir, const std::string& name) {
  std::ifstream f(dir + "/" + name, std::ios::binary);
  if (!f) throw std::runtime_error("template not found: " + dir + "/" + name);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string render(const std::string& dir, const std::string& name, const mst::data& d) {
  mst::mustache t{read_template(dir, name)};
  if (!t.is_valid()) throw std::runtime_error("template " + name + ": " + t.error_message());
  std::string out = t.render(d);
  if (!t.is_valid()) throw std::runtime_error("template " + name + ": " + t.error_message());
  return out;
}

std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string quoted(const std::vector<std::string>& v) {
  std::vector<std::string> q;
  for (const auto& s : v) q.push_back("\"" + s + "\"");
  return joined(q, ", ");
}

// A registry name as a C++ identifier of the typed interface: registry names are already
// identifiers (registry.hpp); refuse anything else instead of emitting code that does not compile.
std::string symbol_name(const std::string& n) {
  bool ok = !n.empty() && !std::isdigit(static_cast<unsigned char>(n[0]));
  for (char c : n) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!ok) throw std::logic_error("emit: registry name '" + n + "' is not a C++ identifier");
  return n;
}

}  // namespace

std::map<std::string, std::string> generate_all(const std::string& tdir) {
  std::map<std::string, std::string> files;
  mst::data kernels_list{mst::data::type::list};
  nlohmann::ordered_json manifest;
  manifest["generator"] = "hhc-derive";
  manifest["kernels"] = nlohmann::ordered_json::array();
  const std::vector<Program> programs = all_programs();
  for (const Program& p : programs) {
    const JacobianProgram jp = build_jacobian(p);
    const KernelCode kc = lower_program(p, jp);
    std::vector<std::string> outs, jac_cols;
    for (const auto& o : p.outputs) outs.push_back(o.name);
    for (const auto& j : p.jac_inputs) jac_cols.push_back(std::to_string(p.input_index(j)));
    mst::data d;
    d.set("name", p.name);
    d.set("description", p.description);
    d.set("derivation", p.derivation);
    d.set("n_in", std::to_string(p.inputs.size()));
    d.set("n_out", std::to_string(p.outputs.size()));
    d.set("n_jac", std::to_string(p.jac_inputs.size()));
    d.set("n_jac_total", std::to_string(p.outputs.size() * p.jac_inputs.size()));
    d.set("n_jac_nonzero", std::to_string(kc.n_jac_nonzero));
    d.set("in_packing", joined(p.inputs, ", "));
    d.set("out_packing", joined(outs, ", "));
    d.set("jac_packing", joined(p.jac_inputs, ", "));
    d.set("in_names", quoted(p.inputs));
    d.set("out_names", quoted(outs));
    d.set("jac_cols", joined(jac_cols, ", "));
    d.set("ops_load", kc.ops_load.str());
    d.set("ops_total", kc.ops_total.str());
    d.set("ops_load_total", std::to_string(kc.ops_load.total()));
    d.set("ops_all_total", std::to_string(kc.ops_total.total()));
    mst::data ins{mst::data::type::list};
    for (std::size_t i = 0; i < p.inputs.size(); ++i) {
      mst::data e;
      e.set("name", p.inputs[i]);
      e.set("index", std::to_string(i));
      e.set("description", Registry::instance().info(p.inputs[i]).description);
      ins.push_back(e);
    }
    d.set("inputs", ins);
    mst::data os{mst::data::type::list};
    for (std::size_t i = 0; i < p.outputs.size(); ++i) {
      mst::data e;
      e.set("name", p.outputs[i].name);
      e.set("index", std::to_string(i));
      e.set("eqn", p.outputs[i].eqn);
      e.set("description", p.outputs[i].description);
      e.set("ref", kc.out_refs[i]);
      os.push_back(e);
    }
    d.set("outputs", os);
    // The typed interface (docs/codegen.md "Typed interface"): every in[] slot and Jacobian column
    // names its registry symbol; jac[] entries are named {output}_D_{column}.
    std::vector<std::string> in_syms, col_syms;
    for (const auto& n : p.inputs) in_syms.push_back("Symbol::" + symbol_name(n));
    for (const auto& n : p.jac_inputs) col_syms.push_back("Symbol::" + symbol_name(n));
    d.set("in_symbols", joined(in_syms, ", "));
    d.set("col_symbols", joined(col_syms, ", "));
    mst::data cols{mst::data::type::list};
    for (std::size_t j = 0; j < p.jac_inputs.size(); ++j) {
      mst::data e;
      e.set("name", p.jac_inputs[j]);
      e.set("index", std::to_string(j));
      cols.push_back(e);
    }
    d.set("columns", cols);
    mst::data jrows{mst::data::type::list};
    const std::size_t nj = p.jac_inputs.size();
    for (std::size_t i = 0; nj > 0 && i < p.outputs.size(); ++i) {
      std::vector<std::string> entries;
      for (std::size_t j = 0; j < nj; ++j)
        entries.push_back(symbol_name(p.outputs[i].name) + "_D_" + symbol_name(p.jac_inputs[j]) + " = " + std::to_string(i * nj + j));
      mst::data e;
      e.set("entries", joined(entries, ", "));
      jrows.push_back(e);
    }
    d.set("jac_rows", jrows);
    d.set("has_columns", nj > 0 ? mst::data::type::bool_true : mst::data::type::bool_false);
    d.set("load_code", joined(kc.load_lines, "\n"));
    std::vector<std::string> jassign;
    for (const auto& [k, r] : kc.jac_refs) jassign.push_back("    jac[" + std::to_string(k) + "] = " + r + ";");
    d.set("jac_code", joined(kc.jac_lines, "\n"));
    d.set("jac_assign", joined(jassign, "\n"));
    d.set("has_jac", p.with_jacobian ? mst::data::type::bool_true : mst::data::type::bool_false);
    files[p.name + ".hpp"] = render(tdir, "kernel.hpp.mustache", d);
    files[p.name + ".cpp"] = render(tdir, "kernel.cpp.mustache", d);
    kernels_list.push_back(d);  // the index and the typed interface (interface.hpp) read it
    nlohmann::ordered_json mk;
    mk["name"] = p.name;
    mk["description"] = p.description;
    mk["derivation"] = p.derivation;
    mk["inputs"] = p.inputs;
    mk["outputs"] = outs;
    mk["jacobian_columns"] = p.jac_inputs;
    mk["jacobian_nonzeros"] = kc.n_jac_nonzero;
    mk["ops_load"] = kc.ops_load.total();
    mk["ops_load_and_jacobian"] = kc.ops_total.total();
    mk["ops_detail"] = {{"add", kc.ops_total.add}, {"mul", kc.ops_total.mul}, {"div", kc.ops_total.div},
                        {"sqrt", kc.ops_total.sqrt}, {"trig", kc.ops_total.trig}, {"pow", kc.ops_total.pow}};
    manifest["kernels"].push_back(mk);
  }
  // The registry's kernel-input symbols (every symbol but the intermediates), in creation order.
  mst::data syms{mst::data::type::list};
  int n_sym = 0;
  for (const SymbolInfo& s : Registry::instance().all()) {
    if (s.kind == SymbolKind::Intermediate) continue;
    mst::data e;
    e.set("name", symbol_name(s.name));
    e.set("index", std::to_string(n_sym++));
    e.set("description", s.description);
    syms.push_back(e);
  }
  mst::data idx;
  idx.set("kernels", kernels_list);
  idx.set("symbols", syms);
  idx.set("n_symbols", std::to_string(n_sym));
  files["interface.hpp"] = render(tdir, "interface.hpp.mustache", idx);
  files["kernels.hpp"] = render(tdir, "index.hpp.mustache", idx);
  files["kernels.cpp"] = render(tdir, "index.cpp.mustache", idx);
  files["manifest.json"] = manifest.dump(2) + "\n";
  return files;
}

}  // namespace hhc::derive
