// Aerodynamic loads (Eqns 4.7-4.34) and inertia loads (Eqns 5.1-5.28), implicit, as staged programs.
#include <stdexcept>

#include "hhc_derive/model.hpp"
#include "hhc_derive/ordering.hpp"
#include "hhc_derive/registry.hpp"

namespace hhc::derive {

using GiNaC::cos;
using GiNaC::ex;
using GiNaC::numeric;
using GiNaC::sin;
using GiNaC::sqrt;

namespace {

const std::vector<std::string> kStateInputs = {
    "v", "w", "phi", "v_x", "w_x",                     // displacements and slopes
    "v_d", "w_d", "phi_d", "v_x_d", "w_x_d",           // first psi derivatives
    "v_dd", "w_dd", "phi_dd", "v_x_dd", "w_x_dd",      // second psi derivatives
    "u", "u_d", "u_dd",                                // axial displacement (runtime, spanwise integral)
    "theta_G", "theta_G_d", "theta_G_dd"};             // total pitch (Eqn 4.1)

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Drop inputs the program's expressions do not depend on (keeps packing minimal and honest).
void prune_inputs(Program& p) {
  auto used = [&](const std::string& n) {
    const auto& s = S(n);
    for (const auto& st : p.stages)
      if (st.expr.has(s)) return true;
    for (const auto& o : p.outputs)
      if (o.expr.has(s)) return true;
    return false;
  };
  std::vector<std::string> in, jin;
  for (const auto& n : p.inputs)
    if (used(n)) in.push_back(n);
  for (const auto& n : p.jac_inputs)
    if (used(n)) jin.push_back(n);
  p.inputs = in;
  p.jac_inputs = jin;
}

// The relative velocities in the deformed (4.44-4.47) and deformed-rotated (4.13, 4.48, 4.49) frames.
struct VelocityStages {
  ex Uy2, Uz2, Uy2_d, Uz2_d;
};
VelocityStages velocity_stages(Program& p) {
  const Kinematics k = kinematics();
  const ex phi = S("phi");
  p.let("U_y1", k.U1[1], "4.45", "U_y1_d");
  p.let("U_z1", k.U1[2], "4.44", "U_z1_d");
  p.let("U_y1_d", k.U1_d[1], "4.47");
  p.let("U_z1_d", k.U1_d[2], "4.46");
  const ex Uy1 = S("U_y1"), Uz1 = S("U_z1");
  // 4.13 (from 2.6): velocities in the double-primed system; their psi derivatives 4.48, 4.49.
  const ex Uy2 = p.let("U_y2", Uy1 * cos(phi) - Uz1 * sin(phi), "4.13", "U_y2_d");
  const ex Uz2 = p.let("U_z2", Uy1 * sin(phi) + Uz1 * cos(phi), "4.13", "U_z2_d");
  const auto& reg = Registry::instance();
  const ex Uy2_d = p.let("U_y2_d", reg.ddpsi(Uy1 * cos(phi) - Uz1 * sin(phi)), "4.48");
  const ex Uz2_d = p.let("U_z2_d", reg.ddpsi(Uy1 * sin(phi) + Uz1 * cos(phi)), "4.49");
  return {Uy2, Uz2, Uy2_d, Uz2_d};
}

}  // namespace

Program aero_program(const std::string& name) {
  Program p;
  p.name = name;
  p.derivation = "hhc::derive::aero_program(\"" + name + "\")";
  const bool unsteady = name == "aero_unsteady";
  const bool quasisteady = name == "aero_quasisteady";
  const bool typical = name == "aero_typical_section";
  if (!unsteady && !quasisteady && !typical) throw std::invalid_argument("aero_program: " + name);
  p.description = unsteady ? "implicit unsteady aerodynamic loads, H as input (Eqns 4.13-4.34)"
                  : quasisteady
                      ? "implicit quasisteady aerodynamic loads, H = Q/2 (Eqns 4.13-4.34, 4.64)"
                      : "implicit loads with the typical-section lift deficiency of Ref. 13 (Eqns 4.24-4.27)";
  std::vector<std::string> aero_in = unsteady ? std::vector<std::string>{"H"}
                                     : typical ? std::vector<std::string>{"H_TS", "Q_TS"}
                                               : std::vector<std::string>{};
  p.jac_inputs = cat(kStateInputs, aero_in);
  p.inputs = cat(p.jac_inputs, {"psi", "x0", "e1", "beta_p", "mu", "lambda", "Rbar", "bR", "x_A",
                                "CD0_a", "k_nc", "s_rf"});

  const VelocityStages U = velocity_stages(p);
  const ex bR = S("bR"), xA = S("x_A"), k_nc = S("k_nc"), s_rf = S("s_rf"), CD0_a = S("CD0_a");
  const ex half = numeric(1, 2);
  // 4.14: alpha_0 + Delta alpha = theta_G + phi.
  const ex al = S("theta_G") + S("phi");
  const ex al_d = S("theta_G_d") + S("phi_d");
  const ex al_dd = S("theta_G_dd") + S("phi_dd");
  // 4.18: 3/4-chord downwash.
  const ex Q = p.let("Q", U.Uy2 * al - U.Uz2 + bR * (1 - xA) * al_d, "4.18");
  // 4.16 (from 4.7 with 4.14 and 4.15): noncirculatory lift; 4.17: noncirculatory moment
  // (the U_T Q term of 4.8 cancels the one of 4.10, as the report underlines).
  const ex Lnc = p.let("L_nc",
                       k_nc * bR / 2 * (-U.Uz2_d + U.Uy2 * al_d + U.Uy2_d * al - (xA - half) * bR * al_dd),
                       "4.16");
  const ex Mnc = p.let("M_nc",
                       k_nc * bR / 2 *
                           ((xA - 1) * U.Uy2 * al_d - (xA - half) * U.Uz2_d + (xA - half) * U.Uy2_d * al -
                            bR * (numeric(3, 8) + xA * xA - xA) * al_dd),
                       "4.17");
  // Circulatory lift: 4.23 (unsteady, H input), 4.23 with H = Q/2 (quasisteady, 4.64 steady
  // limit), or 4.24 with F = H_TS / Q_TS (typical section, 4.26). Moment 4.20 / 4.25.
  ex Lc_expr;
  if (unsteady) Lc_expr = U.Uy2 * (S("H") + half * Q);
  else if (quasisteady) Lc_expr = U.Uy2 * Q;
  else Lc_expr = (half + S("H_TS") / S("Q_TS")) * U.Uy2 * Q;
  const ex Lc = p.let("L_c", Lc_expr, unsteady ? "4.23" : quasisteady ? "4.23, 4.64" : "4.24, 4.26");
  const ex Mc = p.let("M_c", xA * Lc, typical ? "4.25" : "4.20");
  // 4.28: drag; 4.31-4.33: loads in the double-primed system. s_rf = 1 gives 4.31-4.32 (lift
  // normal to the resultant velocity, correct in reverse flow); s_rf = sign(U_y'') gives 4.29-4.30.
  const ex Umag = p.let("U_mag", sqrt(U.Uy2 * U.Uy2 + U.Uz2 * U.Uz2), "4.28");
  const ex D = p.let("D", CD0_a * (U.Uy2 * U.Uy2 + U.Uz2 * U.Uz2), "4.28");
  const ex Pz2 = p.let("P_za2", Lc * s_rf * U.Uy2 / Umag + Lnc * cos(al), "4.31");
  const ex Py2 = p.let("P_ya2", -Lc * s_rf * U.Uz2 / Umag - Lnc * sin(al) - D, "4.32");
  const ex qx2 = p.let("q_xa2", Mc + Mnc, "4.33");
  // 4.34: to the undeformed coned system with 2.7.
  const Vec3 P = project(frames().T_und, Vec3{0, Py2, Pz2});
  const Vec3 q = project(frames().T_und, Vec3{qx2, 0, 0});
  p.output("P_xa", P[0], "4.34", "aerodynamic force per unit span along e_x, over a rho bR (Omega l)^2");
  p.output("P_ya", P[1], "4.34", "aerodynamic force per unit span along e_y");
  p.output("P_za", P[2], "4.34", "aerodynamic force per unit span along e_z");
  p.output("q_xa", q[0], "4.34", "aerodynamic moment per unit span about e_x, over a rho bR^2 (Omega l)^2");
  p.output("q_ya", q[1], "4.34", "aerodynamic moment per unit span about e_y");
  p.output("q_za", q[2], "4.34", "aerodynamic moment per unit span about e_z");
  p.output("Q", Q, "4.18", "3/4-chord downwash (drives the augmented states, 4.56)");
  prune_inputs(p);
  return p;
}

Program inertia_program() {
  Program p;
  p.name = "inertia";
  p.derivation = "hhc::derive::inertia_program()";
  p.description = "implicit inertia loads by D'Alembert's principle (Eqns 5.1-5.28)";
  p.jac_inputs = kStateInputs;
  p.inputs = cat(p.jac_inputs, {"x0", "e1", "beta_p", "m", "x_I", "I_m2", "I_m3"});
  const Frames& f = frames();
  auto& reg = Registry::instance();
  // Cross-section coordinates: y0, z0 along e'_y, e'_z of a point at body coordinates (eta, zeta),
  // principal axes rotated by the total pitch theta_G (this is how 5.12-5.28 arise).
  const ex eta = reg.intermediate("eta", "chordwise section coordinate (integration variable)");
  const ex zeta = reg.intermediate("zeta", "normal section coordinate (integration variable)");
  reg.set_constant("eta");
  reg.set_constant("zeta");
  const ex th = S("theta_G");
  const ex y0 = eta * cos(th) - zeta * sin(th);
  const ex z0 = eta * sin(th) + zeta * cos(th);
  const ex e1 = S("e1"), x0 = S("x0"), u = S("u"), v = S("v"), w = S("w");
  // 5.5 / 5.7: R = e1 i + (x0 + u) e_x + v e_y + w e_z + y0 e'_y + z0 e'_z (e' from 2.4).
  const Vec3 i_e = row(f.T_cone_inv, 0), k_e = row(f.T_cone_inv, 2);
  const Vec3 ey1 = row(f.T_def, 1), ez1 = row(f.T_def, 2);
  const Vec3 Rp = y0 * ey1 + z0 * ez1;  // 5.6 / 5.8
  const Vec3 R = e1 * i_e + Vec3{x0 + u, v, w} + Rp;
  const Vec3 Rd = ddpsi(R);    // 5.10
  const Vec3 Rdd = ddpsi(Rd);  // 5.11
  // 5.3, 5.9: a = R'' + 2 Omega x R' + Omega x (Omega x R), nondimensional (Omega = 1).
  const Vec3 a = Rdd + ex(2) * cross(k_e, Rd) + cross(k_e, cross(k_e, R));
  // a and R_p are linear in (eta, zeta): a = a0 + eta a_eta + zeta a_zeta, R_p = eta r_eta + zeta r_zeta.
  const char* comp[3] = {"x", "y", "z"};
  Vec3 a0, aeta, azeta, reta, rzeta;
  for (unsigned i = 0; i < 3; ++i) {
    GiNaC::exmap zero{{eta, 0}, {zeta, 0}};
    a0[i] = p.let(std::string("a0_") + comp[i], a[i].subs(zero), "5.3");
    aeta[i] = p.let(std::string("a_eta_") + comp[i], a[i].diff(GiNaC::ex_to<GiNaC::symbol>(eta)), "5.3");
    azeta[i] = p.let(std::string("a_zeta_") + comp[i], a[i].diff(GiNaC::ex_to<GiNaC::symbol>(zeta)), "5.3");
    reta[i] = p.let(std::string("r_eta_") + comp[i], Rp[i].diff(GiNaC::ex_to<GiNaC::symbol>(eta)), "5.8");
    rzeta[i] = p.let(std::string("r_zeta_") + comp[i], Rp[i].diff(GiNaC::ex_to<GiNaC::symbol>(zeta)), "5.8");
  }
  // Section mass integrals (the definitions behind 5.12-5.28): int rho = m, int rho eta = m x_I,
  // int rho zeta = 0 (symmetric section), int rho eta^2 = I_m2, int rho zeta^2 = I_m3, int rho eta zeta = 0.
  const ex m = S("m"), xI = S("x_I"), Im2 = S("I_m2"), Im3 = S("I_m3");
  const Vec3 Pi = ex(-1) * (m * a0 + (m * xI) * aeta);  // 5.1
  const Vec3 qi = ex(-1) * ((m * xI) * cross(reta, a0) + Im2 * cross(reta, aeta) +
                             Im3 * cross(rzeta, azeta));  // 5.2
  for (unsigned i = 0; i < 3; ++i)
    p.output(std::string("P_") + comp[i] + "i", Pi[i], "5.1",
             std::string("inertia force per unit span along e_") + comp[i] + ", over m0 Omega^2 l");
  for (unsigned i = 0; i < 3; ++i)
    p.output(std::string("q_") + comp[i] + "i", qi[i], "5.2",
             std::string("inertia moment per unit span about e_") + comp[i] + ", over m0 Omega^2 l^2");
  prune_inputs(p);
  return p;
}

Program kinematics_program() {
  Program p;
  p.name = "kinematics";
  p.derivation = "hhc::derive::kinematics_program()";
  p.description = "relative air velocities and downwash at a station (Eqns 4.13, 4.18, 4.44-4.49)";
  p.jac_inputs = kStateInputs;
  p.inputs = cat(p.jac_inputs, {"psi", "x0", "e1", "beta_p", "mu", "lambda", "Rbar", "bR", "x_A"});
  const VelocityStages U = velocity_stages(p);
  const ex bR = S("bR"), xA = S("x_A");
  const ex al = S("theta_G") + S("phi"), al_d = S("theta_G_d") + S("phi_d");
  p.output("U_y1", S("U_y1"), "4.45", "U_y' (deformed frame)");
  p.output("U_z1", S("U_z1"), "4.44", "U_z' (deformed frame)");
  p.output("U_y2", U.Uy2, "4.13", "U_y'' (deformed, torsion removed)");
  p.output("U_z2", U.Uz2, "4.13", "U_z''");
  p.output("U_y2_d", U.Uy2_d, "4.48", "dU_y''/dpsi");
  p.output("U_z2_d", U.Uz2_d, "4.49", "dU_z''/dpsi");
  p.output("Q", U.Uy2 * al - U.Uz2 + bR * (1 - xA) * al_d, "4.18", "3/4-chord downwash");
  prune_inputs(p);
  return p;
}

std::vector<Program> all_programs() {
  std::vector<Program> v;
  v.push_back(kinematics_program());
  v.push_back(aero_program("aero_unsteady"));
  v.push_back(aero_program("aero_quasisteady"));
  v.push_back(aero_program("aero_typical_section"));
  v.push_back(inertia_program());
  v.push_back(structural_program());
  // The ordered variants (docs/ordering.md), same packing as their implicit kernels.
  for (const char* n : {"aero_unsteady", "aero_quasisteady", "aero_typical_section", "inertia"})
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i].name == n) {
        Program c = consistent_ordered_program(v[i]);
        Program r = report_ordered_program(v[i]);
        v.push_back(std::move(c));
        v.push_back(std::move(r));
        break;
      }
  // The restore kernels of the attribution (docs/ordering.md 6.5), same packing as their implicit kernels.
  for (const char* n : {"aero_unsteady", "aero_quasisteady", "inertia"})
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i].name == n) {
        auto r = restored_ordered_programs(v[i]);
        for (auto& q : r) v.push_back(std::move(q));
        break;
      }
  return v;
}

}  // namespace hhc::derive
