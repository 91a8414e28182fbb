// Transcription of the report's printed equations (see report_equations.hpp and
// docs/report-equations.md). Line numbers "L1214" refer to the OCR'd report text
// (the OCR text of the report used for the transcription; docs/report-equations.md). One printed line per C++ line.
//
// Reading policy (docs/report-equations.md, "Reading policy"):
//  * glyphs the OCR rendered intact are read literally, star counts included (\dot = one star,
//    \ddot = two stars, \stackrel{*}{} = one star, \stackrel{* *}{} = two stars);
//  * where a base symbol, a ",x" subscript, a bracket or a sign is visibly lost or mangled, the
//    reading follows the typography of the same or of the parallel printed equation;
//  * nothing is read so as to agree with a derivation; every such choice has an OcrNote.
#include "hhc_derive/report_equations.hpp"

#include "hhc_derive/registry.hpp"

#include <stdexcept>

namespace hhc::derive {

namespace {

using GiNaC::cos;
using GiNaC::ex;
using GiNaC::numeric;
using GiNaC::pow;
using GiNaC::sin;

// The registry symbols used by the transcription, under short local names.
struct Sym {
  ex v = S("v"), v_d = S("v_d"), v_dd = S("v_dd");
  ex w = S("w"), w_d = S("w_d"), w_dd = S("w_dd");
  ex phi = S("phi"), phi_d = S("phi_d"), phi_dd = S("phi_dd");
  ex v_x = S("v_x"), v_x_d = S("v_x_d"), v_x_dd = S("v_x_dd");
  ex w_x = S("w_x"), w_x_d = S("w_x_d"), w_x_dd = S("w_x_dd");
  ex u = S("u"), u_d = S("u_d"), u_dd = S("u_dd");
  ex th = S("theta_G"), th_d = S("theta_G_d"), th_dd = S("theta_G_dd");
  ex psi = S("psi");
  ex x0 = S("x0"), e1 = S("e1"), bp = S("beta_p"), mu = S("mu"), lam = S("lambda");
  ex R = S("Rbar"), bR = S("bR"), xA = S("x_A"), CD0a = S("CD0_a");
  ex m = S("m"), xI = S("x_I"), I2 = S("I_m2"), I3 = S("I_m3");
  ex H = S("H");
  ex sb = sin(bp), cb = cos(bp), sp = sin(psi), cp = cos(psi);
  ex st = sin(th), ct = cos(th);
};

const ex half = numeric(1, 2);

}  // namespace

const Transcribed& find_transcribed(const std::vector<Transcribed>& list, const std::string& quantity) {
  for (const auto& t : list)
    if (t.quantity == quantity) return t;
  throw std::out_of_range("find_transcribed: no quantity '" + quantity + "'");
}

// ------------------------------------------------------------------------------------------------
// 4.41, 4.42, 4.44-4.47 (report L1199-L1260)
// ------------------------------------------------------------------------------------------------
std::vector<Transcribed> transcribed_velocities() {
  const Sym s;
  const ex &v = s.v, &v_d = s.v_d, &v_dd = s.v_dd, &w = s.w, &w_d = s.w_d, &w_dd = s.w_dd;
  const ex &phi = s.phi, &phi_d = s.phi_d, &v_x = s.v_x, &v_x_d = s.v_x_d, &w_x = s.w_x,
           &w_x_d = s.w_x_d, &u = s.u, &u_d = s.u_d, &u_dd = s.u_dd;
  const ex &x0 = s.x0, &e1 = s.e1, &mu = s.mu, &lam = s.lam, &R = s.R;
  const ex &sb = s.sb, &cb = s.cb, &sp = s.sp, &cp = s.cp;
  std::vector<Transcribed> out;

  // ---- 4.41: V_EA / (Omega l) in the primed system (L1199-L1203) --------------------------------
  ex VEAx = (w_x * v - v_x * w) * sb + (v_x * (x0 + u) - v) * cb + v_x * (e1 + v_d)  // L1199
            + u_d + w_x * w_d;                                                           // L1200
  ex VEAy = (phi * v - w) * sb + (x0 + u + v * (w_x * phi + v_x)) * cb                  // L1200
            - u_d * (w_x * phi + v_x) + phi * w_d + v_d + e1;                            // L1201
  ex VEAz = (v + w * (phi + v_x * w_x)) * sb                                             // L1201
            + (w_x * v - w_x * v_x * (x0 + u) - phi * (v_x * v + u + x0)) * cb          // L1202
            - w_x * v_x * (v_d - e1) - w_x * u + phi * (v_x * u - v_d - e1) + w_d;      // L1203
  out.push_back({"4.41", "V_EA_x1", VEAx,
                 {{"\\stackrel{*}{u}^{*}+w_{, x} *^{*}", "u_d + w_x*w_d",
                   "the base symbol of '*^{*}' is lost; w is the only symbol left for the "
                   "w_x factor (e_x' has a w_x e_z component and the z velocity is w*)"},
                  {"v_{, x}\\left(e_{1}+\\stackrel{*}{v}\\right)", "v_x*(e1 + v_d)",
                   "literal; no U_x' is printed, so this component has no internal check"}}});
  out.push_back({"4.41", "V_EA_y1", VEAy,
                 {{"-{ }_{u}^{u}\\left(w_{, x} \\phi+v_{, x}\\right)", "-u_d*(w_x*phi + v_x)",
                   "'{ }_{u}^{u}' read as u-star (cf. the same product -w_x phi u* - v_x u* in 4.45); "
                   "alternative: -u*(w_x phi + v_x) without star"},
                  {"\\phi \\stackrel{*}{w}^{*}+v_{v}+e_{1}", "phi*w_d + v_d + e1",
                   "doubled star on w read as one star (4.45 prints +phi w*); 'v_{v}' read as v*"}}});
  out.push_back({"4.41", "V_EA_z1", VEAz,
                 {{"-w_{, x} v_{, x}\\left(v^{*}-e_{1}\\right)", "-w_x*v_x*(v_d - e1)",
                   "literal sign; 4.44 prints -w_x v_x v* - w_x v_x e1, i.e. (v* + e1); the minus is "
                   "probably an OCR misread of a plus (the check 4.44 = 4.41 - 4.42 documents it)"},
                  {"-w_{, x} u+\\phi\\left(v_{, x} u-\\stackrel{*}{v}-e_{1}\\right)",
                   "-w_x*u + phi*(v_x*u - v_d - e1)",
                   "literal: no star on either u; 4.44 prints -w_x u* + phi v_x u* (stars probably "
                   "lost in OCR); alternative -w_x*u_d + phi*(v_x*u_d - v_d - e1)"},
                  {"\\stackrel{w}{w}^{*}", "w_d", "one star"}}});

  // ---- 4.42: V_A / (Omega l) = Rbar * [ ... ] (L1204-L1208) -----------------------------------
  ex VAx = R * (-v_x * mu * sp + (cb - w_x * sb) * mu * cp                                  // L1204
                - (sb + w_x * cb) * lam);                                                   // L1205
  ex VAy = R * (-mu * sp - (phi * sb                                                       // L1205
                            + (w_x * phi + v_x) * cb) * mu * cp + ((w_x * phi + v_x) * sb - phi * cb) * lam);  // L1206
  ex VAz = R * ((w_x * v_x + phi) * mu * sp + (-sb + (phi * v_x - w_x) * cb) * mu * cp    // L1207
                + ((w_x - phi * v_x) * sb - cb) * lam);                                    // L1208
  out.push_back({"4.42", "V_A_x1", VAx,
                 {{"\\Omega R\\left[...\\right]", "Rbar*[...]",
                   "V_A/(Omega l) = (R/l) [ ]: the report's Omega R factor nondimensionalized by Omega l"}}});
  out.push_back({"4.42", "V_A_y1", VAy, {}});
  out.push_back({"4.42", "V_A_z1", VAz, {}});

  // ---- 4.44: U_z' (L1224-L1211) ----------------------------------------------------------------
  ex Uz1 = -(w_x * v_x + phi) * R * mu * sp                                                      // L1224
           + (sb + cb * (w_x - phi * v_x)) * R * mu * cp                                         // L1225
           + (sb * (-w_x + phi * v_x) + cb) * R * lam                                            // L1226
           + sb * (w_x * v_x * w + phi * w + v)                                                  // L1227
           + cb * (-w_x * v_x * u - w_x * v_x * x0 + w_x * v - phi * v_x * v - phi * u - phi * x0)  // L1228
           - w_x * v_x * v_d - w_x * v_x * e1 - w_x * u_d + phi * v_x * u_d - phi * v_d - phi * e1 + w_d;  // L1229
  out.push_back({"4.44", "U_z1", Uz1,
                 {{"-\\bar{w}_{, x} \\bar{v}, x \\bar{u}", "-w_x*v_x*u", "missing subscript comma only"},
                  {"\\bar{x}_{o}", "x0", "letter o for zero"},
                  {"-\\bar{w}_{, x^{\\bar{v}}, x^{\\frac{*}{v}}}", "-w_x*v_x*v_d",
                   "subscripts run together; \\frac{*}{v} is the OCR's rendering of a starred v"},
                  {"\\frac{*}{\\bar{u}}, \\frac{*}{\\bar{v}}, \\frac{*}{w}", "u_d, v_d, w_d",
                   "\\frac{*}{q} is the OCR's rendering of a starred q (one star) throughout"}}});

  // ---- 4.45: U_y' (L1230-L1233) ----------------------------------------------------------------
  ex Uy1 = R * mu * sp + (phi * sb + cb * (w_x * phi + v_x)) * R * mu * cp                     // L1230
           + (-sb * (w_x * phi + v_x) + phi * cb) * R * lam                                      // L1231
           + sb * (phi * v - w) + cb * (w_x * phi * v + v_x * v + u + x0)                         // L1232
           - w_x * phi * u_d + phi * w_d - v_x * u_d + v_d + e1;                                  // L1233
  out.push_back({"4.45", "U_y1", Uy1,
                 {{"\\cos \\beta_{p}\\left(\\bar{w}_{, x} \\phi+\\bar{v}_{x}\\right)", "v_x",
                   "missing comma in the slope subscript"},
                  {"-\\bar{w}_{, x} \\phi^{\\frac{*}{u}}+\\phi^{\\stackrel{*}{w}}-\\bar{v}_{, x^{\\prime}}^{\\frac{*}{\\bar{u}}}",
                   "-w_x*phi*u_d + phi*w_d - v_x*u_d",
                   "stars attached as superscripts of the preceding factor; the prime in "
                   "x^{\\prime} is noise"}}});

  // ---- 4.46: dU_z'/dpsi (L1241-L1233) ----------------------------------------------------------
  ex Uz1d = (-sb + cb * (-w_x + phi * v_x) - (w_x * v_x_d + v_x * w_x_d + phi_d)) * R * mu * sp  // L1241
            + (cb * (-phi * v_x_d - v_x * phi_d + w_x_d) - (w_x * v_x + phi)) * R * mu * cp     // L1242
            + (sb * (phi * v_x_d + v_x * phi_d - w_x_d)) * R * lam                               // L1243
            // [between L1243 and L1249: one or more printed lines lost in the OCR; see the notes]
            + cb * (-phi * v_x_d * v - phi * u_d - v_x * phi_d * v - v_x * w_x_d * u - v_x * w_x_d * x0  // L1249
                    - phi_d * u - phi_d * x0 + w_x_d * v)                                       // L1249
            + v_x * phi_d * u_d - v_x * w_x_d * v_d - v_x * w_x_d * e1 + w_dd - phi_d * v_d - phi_d * e1  // L1255
            - w_x_d * u_d;                                                                      // L1255
  out.push_back({"4.46", "U_z1_d", Uz1d,
                 {{"-\\left(\\bar{w}_{, x^{*}}{ }_{, x}^{*}+\\bar{v}_{, x^{*}} \\stackrel{*}{w^{\\prime}}, \\stackrel{*}{\\phi}\\right)",
                   "-(w_x*v_x_d + v_x*w_x_d + phi_d)",
                   "base symbol of the first starred slope lost ('{ }_{, x}^{*}'): read v*_x (the "
                   "only slope left in the product w_x ()_x); the comma before phi* read as '+'. "
                   "Alternatives: w_x w*_x; '-phi*' for the last term"},
                  {"-\\phi^{\\frac{*}{\\nu}}-\\bar{v}_{, x} \\stackrel{*}{\\phi}+\\stackrel{*}{w_{w}}, x",
                   "-phi*v_x_d - v_x*phi_d + w_x_d",
                   "no ',x' visible on the starred v ('\\nu' = v): read v*_x because the same "
                   "bracket of 4.44, cos(beta_p)(w_x - phi v_x), has the slope; alternative "
                   "-phi*v_d (this reading is therefore not independent of the 4.46 = d(4.44) check)"},
                  {"\\sin \\beta_{p}\\left(\\phi^{\\stackrel{*}{v}}+\\bar{v}_{, x} \\stackrel{*}{\\phi}-\\frac{*}{w}, x\\right)",
                   "sb*(phi*v_x_d + v_x*phi_d - w_x_d)",
                   "as above: ',x' of the starred v not visible; read v*_x (bracket of 4.44 "
                   "sin(beta_p)(-w_x + phi v_x)); alternative phi*v_d"},
                  {"\\end{aligned} $$ $$ \\begin{aligned} & \\left.-\\phi^{\\frac{*}{\\bar{v}}}, x^{\\bar{v}}-\\phi^{\\frac{*}{u}}-...+\\stackrel{*}{w_{,}}, \\bar{v}\\right)",
                   "cos(beta_p)*( -phi v*_x v - phi u* - v_x phi* v - v_x w*_x u - v_x w*_x x0 - phi* u - phi* x0 + w*_x v )",
                   "the OCR breaks the display here: the fragment opens with '\\left.' and closes a "
                   "bracket whose opening is not in the text, so at least one printed line is lost "
                   "(4.44 has a 'sin beta_p(...)' line and a 'cos beta_p(...)' line at this place). "
                   "Reading: the surviving fragment is the tail of the 'cos beta_p(' group and is "
                   "multiplied by cos(beta_p); alternative: no factor. The lost terms are not "
                   "transcribed (they are not in the text); the test lists them"},
                  {"+\\bar{v}_{, x} \\stackrel{*}{\\phi} \\stackrel{*}{u}-\\bar{v}_{,} x^{\\stackrel{*}{w}}, x^{\\frac{*}{v}}-\\bar{v}_{,} x^{\\frac{*}{w}}, x^{\\bar{e}_{1}}+\\stackrel{* *}{w}-\\stackrel{*}{\\phi} \\stackrel{*}{\\bar{v}}-\\stackrel{*}{\\phi} \\bar{e}_{1}-\\frac{*}{w_{w}}, x^{\\frac{*}{u}}",
                   "+v_x*phi_d*u_d - v_x*w_x_d*v_d - v_x*w_x_d*e1 + w_dd - phi_d*v_d - phi_d*e1 - w_x_d*u_d",
                   "subscripts run together; no real ambiguity"}}});

  // ---- 4.47: dU_y'/dpsi (L1256-L1239) ----------------------------------------------------------
  ex Uy1d = (-phi * sb - cb * (w_x * phi + v_x)) * R * mu * sp                                 // L1256
            + (phi_d * sb + cb * (w_x * phi_d + phi * w_x_d + v_x_d) + 1) * R * mu * cp        // L1257
            + (-sb * (w_x * phi_d + phi * w_x_d + v_x_d) + phi_d * cb) * R * lam              // L1258
            + sb * (phi * v_d + phi_d * v - w_d)                                                // L1259
            + cb * (w_x * phi * v_d + w_x * phi_d * v + phi * w_x_d * v + v_x * v_d + v_x_d * v + u_d)  // L1259
            - w_x * phi * u_d - w_x * phi_d * u_d + phi * w_d - phi * w_x_d * u_d - v_x * u_dd  // L1260
            + phi_d * w_d + v_dd - v_x_d * u_d;                                                 // L1260
  out.push_back({"4.47", "U_y1_d", Uy1d,
                 {{"\\phi_{\\underline{*}}^{w_{, x}}+\\stackrel{\\stackrel{*}{\\bar{v}}}{, x}", "phi*w_x_d + v_x_d",
                   "stacked stars; no real ambiguity"},
                  {"\\bar{v}_{, x}{ }_{x}^{*}", "v_x*v_d",
                   "base symbol of the starred factor lost; read v* (the remaining factor of the "
                   "cos(beta_p) group: 4.45 has v_x v); alternatives v_x*v_x_d, v_x_d*v (but v*_x v "
                   "follows explicitly)"},
                  {"-\\bar{w}_{, x} \\phi^{\\stackrel{*}{u}}", "-w_x*phi*u_d",
                   "literal: one star on u. Alternative: -w_x*phi*u_dd (a lost second star; "
                   "d/dpsi of 4.45's -w_x phi u* has -w_x phi u**, see the check)"},
                  {"-\\bar{w}_{, x} \\dot{\\phi}^{\\stackrel{*}{u}}", "-w_x*phi_d*u_d", "\\dot = one star"},
                  {"+\\phi^{\\stackrel{*}{w}}", "+phi*w_d",
                   "literal: one star on w. Alternative +phi*w_dd (a lost second star; "
                   "d/dpsi of 4.45's +phi w* has +phi w**, see the check)"},
                  {"+{ }^{* *}", "+v_dd",
                   "base symbol lost; read v** (4.45 ends '+ v* + e1'); alternative: drop the term"},
                  {"-\\frac{*}{\\bar{v}}, x^{\\frac{*}{u}}", "-v_x_d*u_d", "no real ambiguity"}}});
  return out;
}

// ------------------------------------------------------------------------------------------------
// 5.12-5.28 (report L1521-L1566); dots are d/dpsi (theta_G_d, theta_G_dd)
// ------------------------------------------------------------------------------------------------
std::vector<Transcribed> transcribed_section_integrals() {
  const Sym s;
  const ex &m = s.m, &xI = s.xI, &I2 = s.I2, &I3 = s.I3, &td = s.th_d, &tdd = s.th_dd;
  const ex &st = s.st, &ct = s.ct;
  std::vector<Transcribed> out;
  out.push_back({"5.12", "int rho y0 dA", m * xI * ct, {}});                                  // L1521
  out.push_back({"5.13", "int rho z0 dA", m * xI * st, {}});                                  // L1522
  out.push_back({"5.14", "int rho ydot0 dA", -m * xI * td * st, {}});                          // L1523
  out.push_back({"5.15", "int rho zdot0 dA", m * xI * td * ct, {}});                           // L1524
  out.push_back({"5.16", "int rho yddot0 dA", -m * xI * (pow(td, 2) * ct + tdd * st), {}});    // L1530
  out.push_back({"5.17", "int rho zddot0 dA", m * xI * (-pow(td, 2) * st + tdd * ct),         // L1536
                 {{"m x_{( }\\left(-\\dot{\\theta}_{G}^{2} ...", "m*x_I*(...)",
                   "'x_{( }' is x_I with the subscript misread"}}});
  out.push_back({"5.18", "int rho y0^2 dA", I2 * pow(ct, 2) + I3 * pow(st, 2), {}});           // L1542
  out.push_back({"5.19", "int rho y0 ydot0 dA", (I3 - I2) * td * st * ct, {}});                // L1548
  out.push_back({"5.20", "int rho y0 yddot0 dA",
                 -I2 * ct * (pow(td, 2) * ct + tdd * st)                                       // L1549
                     + I3 * st * (-pow(td, 2) * st + tdd * ct),                                // L1550
                 {{"\\int_{A} \\rho y_{0} \\dot{y}_{0} d A=-I_{m 2} \\cos \\theta_{G}\\left(\\dot{\\theta}_{G}^{2} ...\\tag{5.20}",
                   "left-hand side int rho y0 yddot0 dA",
                   "the OCR prints the same left-hand side 'y0 ydot0' as 5.19; the right-hand side "
                   "has theta_G** and the sequence 5.12-5.28 needs y0 yddot0 here, so the second "
                   "dot is surely lost. Alternative (literal): a second 'int rho y0 ydot0 dA', "
                   "which would contradict 5.19"}}});
  out.push_back({"5.21", "int rho y0 z0 dA", (I2 - I3) * st * ct, {}});                        // L1551
  out.push_back({"5.22", "int rho y0 zdot0 dA", I2 * td * pow(ct, 2) + I3 * td * pow(st, 2), {}});  // L1552
  out.push_back({"5.23", "int rho y0 zddot0 dA",
                 I2 * ct * (-pow(td, 2) * st + tdd * ct)                                       // L1553
                     + I3 * st * (pow(td, 2) * ct + tdd * st),                                 // L1554
                 {}});
  out.push_back({"5.24", "int rho z0^2 dA", I2 * pow(st, 2) + I3 * ct,                         // L1555
                 {{"I_{m 2} \\sin { }^{2} \\theta_{G}+I_{m 3} \\cos \\theta_{G}", "I_m2*sin(theta_G)^2 + I_m3*cos(theta_G)",
                   "literal: no exponent on the cosine. Alternative I_m3*cos(theta_G)^2 (the "
                   "square lost in OCR or in print; dimensionally and by symmetry with 5.18 the "
                   "square is expected, see the check)"}}});
  out.push_back({"5.25", "int rho z0 zdot0 dA", (I2 - I3) * td * st * ct, {}});                // L1556
  out.push_back({"5.26", "int rho z0 zddot0 dA",
                 I2 * st * (-pow(td, 2) * st + tdd * ct)                                       // L1557
                     - I3 * ct * (pow(td, 2) * ct + tdd * st),                                 // L1558
                 {}});
  out.push_back({"5.27", "int rho z0 ydot0 dA", -I2 * td * pow(st, 2) - I3 * td * pow(ct, 2), {}});  // L1564
  out.push_back({"5.28", "int rho z0 yddot0 dA",
                 -I2 * st * (pow(td, 2) * ct + tdd * st)                                       // L1565
                     - I3 * ct * (-pow(td, 2) * st + tdd * ct),                                // L1566
                 {{"\\left.\\int_{A} \\rho z_{0} \\ddot{y}_{0} d A=-I_{m 2} \\sin \\theta_{G} \\dot{\\theta}_{G}^{2} \\cos \\theta_{G}+\\ddot{\\theta}_{G} \\sin \\theta_{G}\\right)",
                   "-I_m2*sin(theta_G)*(theta_G_d^2*cos(theta_G) + theta_G_dd*sin(theta_G))",
                   "the opening parenthesis after sin(theta_G) is misplaced by the OCR (it appears "
                   "as a stray '\\left.' before the integral); reading restores it. Alternative "
                   "(unbalanced literal): -I_m2*sin*theta_G_d^2*cos + theta_G_dd*sin"}}});
  return out;
}

std::vector<GiNaC::ex> report_F() {
  const Sym s;
  std::vector<ex> F(8);
  F[1] = s.e1 + s.x0 + s.R * s.mu * s.sp;                                   // L1345
  F[2] = s.lam * s.R + s.mu * s.R * s.bp * s.cp;                            // L1346
  F[3] = s.mu * s.R * s.cp;                                                 // L1347
  F[4] = s.bR * (1 - s.xA);                                                 // L1348
  F[5] = s.bR * (s.xA - half);                                              // L1345
  F[6] = s.R * s.mu * s.sp;                                                 // L1346
  F[7] = s.bR * (numeric(3, 8) + pow(s.xA, 2) - s.xA);                      // L1347
  return F;
}

// ------------------------------------------------------------------------------------------------
// 4.53-4.55 (report L1303-L1337), F1..F7 as printed (L1345-L1348)
// ------------------------------------------------------------------------------------------------
std::vector<Transcribed> transcribed_explicit_aero_parts() {
  const Sym s;
  const ex &v = s.v, &v_d = s.v_d, &w = s.w, &w_d = s.w_d, &w_dd = s.w_dd, &phi = s.phi,
           &phi_d = s.phi_d, &phi_dd = s.phi_dd, &v_x = s.v_x, &v_x_d = s.v_x_d, &w_x = s.w_x,
           &w_x_d = s.w_x_d, &v_dd = s.v_dd;
  const ex &th = s.th, &thd = s.th_d, &thdd = s.th_dd, &bp = s.bp, &bR = s.bR, &xA = s.xA,
           &H = s.H, &CD0a = s.CD0a;
  const std::vector<ex> F = report_F();
  const ex &F1 = F[1], &F2 = F[2], &F3 = F[3], &F4 = F[4], &F5 = F[5], &F6 = F[6], &F7 = F[7];
  std::vector<Transcribed> out;

  // ---- 4.53: P_za ----------------------------------------------------------------------------
  ex Pza_H = H * (v_d + v_x * F3 + F1);                                                  // L1303
  ex Pza_c = half * (F1 * (F1 * th + F4 * thd - F2)                                      // L1303
                     - F1 * bp * v + (2 * F1 * F3 * th - F2 * F3) * v_x - F1 * F3 * w_x + pow(F1, 2) * phi - F1 * v * w_x  // L1304
                     + (pow(F1, 2) - pow(F3, 2)) * v_x * v_x + 2 * F1 * F3 * v_x * phi + (2 * F1 * th - F2) * v_d - F1 * w_d + F1 * F4 * phi_d  // L1310
                     + 2 * F1 * phi * v_d - F3 * w_x * v_d - F3 * v_x * w_d - v_d * w_d);  // L1311
  ex Pza_nc = bR / 2 * (thdd * F1 - thdd * F5                                            // L1311
                        + bp * F6 + th * F3 + F6 * w_x + F3 * phi - F3 * w_x_d - w_dd + F1 * phi_d);  // L1312
  const std::vector<OcrNote> n_Pza_c = {
      {"-F_{1} \\overline{\\bar{v}} \\bar{w}_{, x}", "-F1*v*w_x",
       "double bar on v read as the plain (nondimensional) v; same glyph in 4.55 L1331"},
      {"+\\left(F_{1}^{2}-F_{3}^{2}\\right) \\bar{v}_{, x} \\bar{v}_{, x}", "(F1^2 - F3^2)*v_x*v_x",
       "literal (v_x squared). The parallel bracket of 4.55 (L1332) prints v_x w_x; alternative "
       "(F1^2 - F3^2)*v_x*w_x (see the check q_xa circulatory = x_A * P_za circulatory)"},
      {"\\left(2 F_{1} \\theta_{G}-F_{2}\\right)^{\\stackrel{*}{v}}", "(2*F1*theta_G - F2)*v_d",
       "star attached as superscript; alternative v_x_d (no ',x' visible)"},
      {"+2 F_{1} \\phi^{\\frac{*}{v}}-F_{3} \\bar{w}_{,} x^{\\frac{*}{v}}-F_{3} \\bar{v}_{, x^{\\prime}}^{\\stackrel{*}{w}}",
       "+2*F1*phi*v_d - F3*w_x*v_d - F3*v_x*w_d",
       "the ',x' after w_{,} is the slope's subscript; alternatives with v_x_d are not supported by "
       "the glyphs"},
      {"-\\frac{\\stackrel{*}{v}}{\\bar{v}}\\right\\}", "-v_d*w_d",
       "garbled stack; read -v* w* as printed in the parallel bracket of 4.55 (L1333 "
       "'-\\stackrel{*}{v} \\stackrel{*}{w}'); alternatives -v_d*v, -v_d^2"}};
  const std::vector<OcrNote> n_Pza_nc = {
      {"\\frac{\\overline{b R}}{2}\\left\\{\\ddot{\\theta}_{G} F_{1}-{ }^{* *}{ }_{G} F_{5}\\right.",
       "bR/2*(theta_G_dd*F1 - theta_G_dd*F5 ...",
       "\\ddot read literally as two stars; the base of '{ }^{* *}{ }_{G}' is lost and read "
       "theta_G** (subscript G). Alternative for the first term: theta_G_d*F1 (the apparent-mass "
       "lift has d(U_y theta_G)/dpsi = F1 theta_G* + F3 theta_G, and 4.54 L1321 prints "
       "theta_G(F1 theta_G* - F5 theta_G** + F3 theta_G) for the same bracket times theta_G)"},
      {"-F_{3} \\stackrel{*}{w_{,}}{ }_{x}", "-F3*w_x_d", "starred slope w*_x"}};

  // ---- 4.54: P_ya ----------------------------------------------------------------------------
  ex Pya_H = -H * (F2 + w_d + v_d * v_x * w_x + v * w_x + v * bp + pow(v_x, 2) * w_x * F3 + w_x * F3);  // L1313
  ex Pya_c = -half * ((F1 * th + F4 * thd - F2) * F2 + bp * (th * F1 - 2 * F2) * v + th * F3 * F2 * v_x  // L1314
                      + F3 * (F1 * th + F4 * thd - 2 * F2) * w_x + F1 * F2 * phi + (F1 * th - 2 * F2 - 2 * bp * F3) * w * w_x  // L1315
                      + (th * pow(F3, 2) + F1 * F2) * v_x * w_x - pow(F3, 2) * pow(w_x, 2) + (F1 * bp * v + F2 * F3 * v_x + F1 * F3 * w_x) * phi  // L1316
                      + (F1 * v_x - 2 * v) * F3 * pow(w_x, 2) + (F1 * v + pow(F3, 2) * v_x) * w_x * phi + F2 * th * v_d  // L1317
                      + (F1 * th + F4 * thd - 2 * F2) * w_d + F2 * F4 * phi_d + (F3 * th * w_x + F2 * phi) * v_d  // L1318
                      + (F1 * phi + F3 * th * v_x - 2 * bp * v - 2 * F3 * w_x) * w_d + F3 * F4 * w_x * phi_d + F3 * phi * w_x * v_d  // L1319
                      + (F3 * phi * v_x + F1 * v_x * w_x - 2 * v * w_x) * w_d + th * v_d * w_d - pow(w_d, 2) + F4 * w_d * phi_d + phi * v_d * w_d);  // L1320
  ex Pya_nc = -half * (th * (F1 * thd - F5 * thdd + F3 * th) + th * bp * F6 + (th * thd * F3 - th * F6) * v_x  // L1321
                       + th * F6 * w_x + (thd * F1 - F5 * thdd + 2 * F3 * th + bp * F6) * phi + F6 * phi * w_x  // L1322
                       + F3 * pow(phi, 2) + th * thd * v_d + pow(th, 2) * F3 * v_x_d - F3 * th * w_x_d + th * F1 * phi_d + F1 * phi * phi_d  // L1328
                       - F3 * phi * w_x_d - th * w_dd + pow(th, 2) * v_dd - phi * w_dd);  // L1329
  ex Pya_d = -CD0a * (pow(F1, 2) + 2 * F1 * v_d + 2 * F1 * F3 * v_x);                     // L1329
  const std::vector<OcrNote> n_Pya_H = {
      {"\\frac{*}{v} \\bar{v}_{, x} \\bar{w}_{, x}", "v_d*v_x*w_x", "no real ambiguity"},
      {"\\bar{v}_{, x}^{2} \\bar{w}_{, x} F_{3}", "v_x^2*w_x*F3", "literal"}};
  const std::vector<OcrNote> n_Pya_c = {
      {"+F_{3}\\left(F_{1} \\theta_{G}+{\\left.F_{4} \\stackrel{*}{\\theta}_{G}-2 F_{2}\\right) \\bar{w}_{, x}",
       "F3*(F1*theta_G + F4*theta_G_d - 2*F2)*w_x", "stray brace/\\left. noise only"},
      {"\\left(F_{1} \\theta_{G}-2 F_{2}-2 \\beta_{p} F_{3}\\right) \\bar{w} \\bar{w}_{, x}, ~}_{\\text {, }}",
       "(F1*theta_G - 2*F2 - 2*beta_p*F3)*w*w_x",
       "literal w (not v) before w_x; trailing ', ~}_{\\text {, }}' is noise. Alternative v*w_x "
       "(w appears nowhere else in 4.53-4.55)"},
      {"+F_{2} \\theta_{G}{ }^{\\frac{*}{v}}", "F2*theta_G*v_d", "alternative F2*theta_G*v_x_d"},
      {"+\\left(F_{3} \\theta_{G} \\bar{w}_{, x}+F_{2} \\phi\\right)^{\\frac{*}{v}}",
       "(F3*theta_G*w_x + F2*phi)*v_d",
       "literal v*; the same starred factor v* already multiplies F2 theta_G on L1317 (the "
       "report would not normally print two v* groups), so one of them may be v*_x"},
      {"\\right)^{\\frac{\\psi}{w}}", "(...)*w_d", "'\\psi' over w is a misread star"},
      {"+F_{3} F_{4} \\bar{w}_{, x}{ }_{x}^{*}", "F3*F4*w_x*phi_d",
       "base symbol of the starred factor lost ('{ }_{x}^{*}': the x is w's subscript). Read "
       "phi* because F4 multiplies only theta_G* or phi* everywhere else in 4.53-4.55; "
       "alternatives theta_G_d, v_x_d, w_x_d"},
      {"+F_{3} \\phi \\bar{w}_{, x}{ }_{x}^{*}", "F3*phi*w_x*v_d",
       "base symbol lost as above; read v*; alternatives w_d, v_x_d, w_x_d"},
      {"+\\theta_{G}{ }^{\\frac{*}{v} \\stackrel{*}{w}}-\\frac{*^{2}}{w^{2}}+F_{4^{*}}^{\\stackrel{*}{w}} \\stackrel{*}{\\phi}+\\phi^{\\stackrel{*}{v} \\stackrel{*}{w}}",
       "+theta_G*v_d*w_d - w_d^2 + F4*w_d*phi_d + phi*v_d*w_d", "stacked stars; no real ambiguity"}};
  const std::vector<OcrNote> n_Pya_nc = {
      {"-\\frac{1}{2}\\left\\{\\theta_{G}\\left(F_{1} \\stackrel{*}{\\theta}_{G}-F_{5}^{* *} \\ddot{\\theta}_{G}+F_{3} \\theta_{G}\\right)",
       "-1/2*(theta_G*(F1*theta_G_d - F5*theta_G_dd + F3*theta_G) ...",
       "literal factor 1/2. This bracket is the apparent-mass lift times (theta_G + phi), and the "
       "apparent-mass lift of 4.53 carries bR/2: alternative -bR/2 (factor lost in OCR or print)"},
      {"+\\theta_{G} \\stackrel{*}{\\theta}_{G} F_{3}-\\theta_{G} F_{6}\\right) \\bar{v}_{, x}",
       "+(theta_G*theta_G_d*F3 - theta_G*F6)*v_x",
       "a closing parenthesis without its opening: read '(' before theta_G theta_G* F3; "
       "alternative: only theta_G F6 multiplies v_x"},
      {"-F_{5}^{* *}{ }_{G}^{*}", "-F5*theta_G_dd", "base lost; the subscript G gives theta_G**"},
      {"+\\theta_{G} \\stackrel{*}{\\theta}_{G}{ }^{\\frac{*}{v}}+\\theta_{G}^{2} F_{3}{ }_{, x}^{\\frac{*}{v}}-F_{3} \\theta_{G}{ }^{\\frac{*}{w}}, x",
       "+theta_G*theta_G_d*v_d + theta_G^2*F3*v_x_d - F3*theta_G*w_x_d", "subscripts run together"},
      {"-\\theta_{G}{ }_{G^{* *}}^{\\stackrel{w}{w}}+\\theta_{G^{2 * *}}^{\\stackrel{2}{v}}",
       "-theta_G*w_dd + theta_G^2*v_dd", "stacked stars; no real ambiguity"}};
  const std::vector<OcrNote> n_Pya_d = {
      {"-\\frac{C_{D 0}}{a_{i}}\\left\\{F_{1}^{2}+2 F_{1} \\frac{*}{v}+2 F_{1} F_{3} \\bar{v}_{, x}\\right\\}",
       "-CD0_a*(F1^2 + 2*F1*v_d + 2*F1*F3*v_x)", "a_i is the lift-curve slope a"}};

  // ---- 4.55: q_xa ----------------------------------------------------------------------------
  ex qxa_H = H * xA * (v_d + v_x * F3 + F1);                                              // L1330
  ex qxa_c = xA / 2 * (F1 * (F1 * th + F4 * thd - F2)                                     // L1330
                       - F1 * bp * v + (2 * F1 * F3 * th - F2 * F3) * v_x - F1 * F3 * w_x + pow(F1, 2) * phi - F1 * v * w_x  // L1331
                       + (pow(F1, 2) - pow(F3, 2)) * v_x * w_x + 2 * F1 * F3 * v_x * phi + (2 * F1 * th - F2) * v_d - F1 * w_d + F1 * F4 * phi_d  // L1332
                       + 2 * F1 * phi * v_d - F3 * w_x * v_d - F3 * v_x * w_d - v_d * w_d);  // L1333
  ex qxa_nc = half * ((F3 * F5 * th + F5 * F6 * bp                                         // L1333
                       - F1 * F4 * thd - bR * F7 * thd) - (F3 * F4 * thd + F5 * F6 * th) * v_x + F5 * F6 * w_x  // L1334
                      + F3 * F5 * phi + F3 * F5 * v_x * w_x - F5 * F6 * v_x * phi - (F4 * thd + F5 * bp) * v_d - F1 * F4 * phi_d  // L1335
                      - (F4 * phi_d + F5 * w_x) * v_d - F3 * F4 * v_x * phi_d + (F1 * F5 * w_x + F3 * F5 * phi + F3 * F5 * th) * v_x_d  // L1336
                      + (F1 * F5 * v_x - F3 * F5) * w_x_d - F5 * w_dd + F5 * th * w_dd - bR * F7 * phi_dd + F5 * phi * w_dd);  // L1337
  const std::vector<OcrNote> n_qxa_c = {
      {"+2 F_{1} \\phi^{\\stackrel{*}{v}}-F_{3} \\bar{w}_{,} x^{\\stackrel{*}{v}}-F_{3} \\bar{v}, x^{\\stackrel{*}{w}}-\\stackrel{*}{v} \\stackrel{*}{w}",
       "+2*F1*phi*v_d - F3*w_x*v_d - F3*v_x*w_d - v_d*w_d", "as in 4.53; here -v* w* is clean"}};
  const std::vector<OcrNote> n_qxa_nc = {
      {"-\\overline{b R} F_{7} \\stackrel{*}{\\theta}_{G}\\right)", "-bR*F7*theta_G_d",
       "literal one star. Alternative theta_G_dd: the pitch-acceleration moment -bR F7 theta_G** "
       "(Theodorsen's b^2(1/8 + a^2) alpha'' term) appears nowhere else in 4.55"},
      {"-F_{1} F_{4}{ }^{*}", "-F1*F4*phi_d",
       "base symbol lost; read phi* (F4 multiplies theta_G* or phi* everywhere else); "
       "alternatives theta_G_d (but F1 F4 theta_G* is already on L1334), v_d, w_d"},
      {"\\left(F_{1} F_{5} \\bar{w}_{, x}+F_{3} F_{5} \\phi+F_{3} F_{5} \\theta_{G}\\right)^{\\frac{*}{v}}, x",
       "(F1*F5*w_x + F3*F5*phi + F3*F5*theta_G)*v_x_d", "starred slope v*_x"},
      {"\\left(F_{1} F_{5}{ }_{,}, x-F_{3} \\bar{v} F_{3} F_{5}\\right)^{\\frac{*}{w}}, x",
       "(F1*F5*v_x - F3*F5)*w_x_d",
       "base of the slope '{ }_{,}, x' lost: read v_x; 'F_{3} \\bar{v} F_{3} F_{5}' read as "
       "F3 F5 with a duplicated, garbled 'F_3 \\bar v'. Alternatives: (F1 F5 w_x - F3 F5), "
       "(F1 F5 v_x - F3 v - F3 F5), (F1 F5 v_x - F3^2 F5 v)"},
      {"+F_{5} \\theta_{G^{\\frac{* *}{w}}}", "+F5*theta_G*w_dd", "literal w; alternative F5*theta_G*v_dd"},
      {"-\\overline{b R} F_{7}^{* *}", "-bR*F7*phi_dd",
       "base symbol lost; read phi** (the torsional acceleration; theta_G on L1334 has its own "
       "bR F7 term); alternative theta_G_dd"},
      {"+F_{5} \\phi^{* *}", "+F5*phi*w_dd",
       "base symbol lost; read w** like the two preceding double-starred terms of the line; "
       "alternative F5*phi*v_dd"}};
  const std::vector<OcrNote> none;
  out.push_back({"4.53", "P_za:H", Pza_H, none});
  out.push_back({"4.53", "P_za:circ", Pza_c, n_Pza_c});
  out.push_back({"4.53", "P_za:nc", Pza_nc, n_Pza_nc});
  out.push_back({"4.54", "P_ya:H", Pya_H, n_Pya_H});
  out.push_back({"4.54", "P_ya:circ", Pya_c, n_Pya_c});
  out.push_back({"4.54", "P_ya:nc", Pya_nc, n_Pya_nc});
  out.push_back({"4.54", "P_ya:drag", Pya_d, n_Pya_d});
  out.push_back({"4.55", "q_xa:H", qxa_H, none});
  out.push_back({"4.55", "q_xa:circ", qxa_c, n_qxa_c});
  out.push_back({"4.55", "q_xa:nc", qxa_nc, n_qxa_nc});
  return out;
}

std::vector<Transcribed> transcribed_explicit_aero() {
  const auto parts = transcribed_explicit_aero_parts();
  std::vector<Transcribed> out;
  for (const char* q : {"P_za", "P_ya", "q_xa"}) {
    const std::string prefix = std::string(q) + ":";
    Transcribed t{"", q, 0, {}};
    for (const auto& p : parts) {
      if (p.quantity.compare(0, prefix.size(), prefix) != 0) continue;
      t.eqn = p.eqn;
      t.expr += p.expr;
      t.notes.insert(t.notes.end(), p.notes.begin(), p.notes.end());
    }
    out.push_back(t);
  }
  return out;
}

// ------------------------------------------------------------------------------------------------
// 5.29-5.34 (report L1574-L1611)
// ------------------------------------------------------------------------------------------------
std::vector<Transcribed> transcribed_explicit_inertia() {
  const Sym s;
  const ex &v = s.v, &v_d = s.v_d, &v_dd = s.v_dd, &w_d = s.w_d, &w_dd = s.w_dd, &phi = s.phi,
           &phi_d = s.phi_d, &phi_dd = s.phi_dd, &v_x = s.v_x, &v_x_d = s.v_x_d, &v_x_dd = s.v_x_dd,
           &w_x = s.w_x, &w_x_d = s.w_x_d, &w_x_dd = s.w_x_dd, &u_d = s.u_d;
  const ex &thd = s.th_d, &thdd = s.th_dd, &st = s.st, &ct = s.ct, &bp = s.bp, &x0 = s.x0,
           &e1 = s.e1, &m = s.m, &xI = s.xI, &I2 = s.I2, &I3 = s.I3;
  std::vector<Transcribed> out;

  ex Pxi = m * (x0 + e1 + 2 * v_d);                                                        // L1574
  out.push_back({"5.29", "P_xi", Pxi,
                 {{"\\bar{m}\\left[\\bar{x}_{0}+\\bar{e}_{1}+2{ }^{*}\\right]", "m*(x0 + e1 + 2*v_d)",
                   "base symbol lost; read v* (Coriolis of the lead-lag rate; the same bracket "
                   "x0 + e1 + 2v* is printed in 5.33 and 5.34); alternative 2*u_d"}}});

  ex Pyi = m * (-v_dd - 2 * u_d + 2 * bp * w_d + v + xI * ct + xI * thdd * (st + phi * ct));  // L1575
  out.push_back({"5.30", "P_yi", Pyi,
                 {{"-{ }^{\\stackrel{* *}{v}}-22^{\\frac{*}{u}}", "-v_dd - 2*u_d",
                   "'22' read as a doubled 2; alternative -22*u_d (implausible)"},
                  {"+\\bar{x}_{I} \\cos \\theta_{G}+x_{I}{ }^{* *}{ }_{G}\\left(\\sin \\theta_{G}+\\phi \\cos \\theta_{G}\\right)",
                   "+x_I*cos(theta_G) + x_I*theta_G_dd*(sin(theta_G) + phi*cos(theta_G))",
                   "'{ }^{* *}{ }_{G}' is theta_G** with the theta lost; x_I and bar x_I are the same"}}});

  ex Pzi = -m * (w_dd + 2 * bp * v_d + bp * (x0 + e1) + xI * thdd * ct);                   // L1576
  out.push_back({"5.31", "P_zi", Pzi,
                 {{"x_{l}{ }^{* *}{ }_{G} \\cos \\theta_{G}", "x_I*theta_G_dd*cos(theta_G)",
                   "x_l is x_I; theta lost under the stars"}}});

  ex qxi = -m * xI * ct * (w_dd + 2 * bp * v_d + bp * (x0 + e1) - phi * v_dd + v + v)      // L1577
           - m * xI * st * (v - v_dd) - (I2 + I3) * (thdd + phi_dd + phi * thd)              // L1578
           - I2 * ((1 + 2 * v_x_d) * st * ct + (2 * phi * v_x_d - bp * v_x + phi) * pow(ct, 2)  // L1579
                   + (2 * w_x_d - phi) * pow(st, 2) + 2 * w_x * thd * st * ct) - I3 * (phi * pow(st, 2)  // L1585
                   + (-phi - w_x * v_x) * pow(ct, 2) - 2 * w_x * thd * st * ct - 2 * v_x * thd * pow(ct, 2));  // L1591
  out.push_back({"5.32", "q_xi", qxi,
                 {{"-\\phi^{* *}+\\bar{v}+\\bar{v}\\right]", "-phi*v_dd + v + v",
                   "base of phi's starred factor lost: read v**; '+v+v' read literally (2v). "
                   "Alternatives: -phi*w_dd; '+phi*v' for '+v+v' (the centrifugal term of a_y "
                   "carried into e_z' by -phi would give -phi(v** - v))"},
                  {"\\left[\\bar{v}-\\stackrel{*}{v}^{* *}\\right]", "(v - v_dd)", "star stack read as two stars"},
                  {"\\left[{ }^{* *}{ }_{G}+{ }^{* *}+\\phi^{\\stackrel{\\rightharpoonup}{\\theta}_{\\theta}^{*}} G\\right]",
                   "(theta_G_dd + phi_dd + phi*theta_G_d)",
                   "two bases lost: theta_G** (subscript G) and phi** (the torsional acceleration); the "
                   "third term read phi theta_G* ('\\rightharpoonup' is a misread star on theta). "
                   "Alternatives: w_x_dd or v_x_dd for the second; phi_d*theta_G_d for the third"},
                  {"\\left(1+2^{\\frac{*}{\\bar{v}}}, x\\right)", "(1 + 2*v_x_d)", "starred slope v*_x"},
                  {"\\left(2 \\phi_{\\bar{v}_{, x}}^{\\stackrel{*}{x}^{\\prime}}-\\beta_{p} \\bar{v}_{, x}+\\phi\\right)",
                   "(2*phi*v_x_d - beta_p*v_x + phi)",
                   "garbled: read 2 phi v*_x; alternatives 2*phi_d*v_x, 2*phi*v_x"},
                  {"2 \\bar{w}_{, x} \\dot{*}_{G}", "2*w_x*theta_G_d", "'\\dot{*}_G' = theta_G*"},
                  {"-\\bar{I}_{m 3}\\left[\\phi \\sin ^{2} \\theta_{G}\\right. ... \\left.\\left.-\\phi-\\bar{w}_{, x} \\bar{v}_{, x}\\right) \\cos ^{2} \\theta_{G}",
                   "-I_m3*(phi*sin^2 + (-phi - w_x*v_x)*cos^2 ...",
                   "the OCR breaks the display between L1585 and L1591: the opening '(' of the "
                   "cos^2 group and whatever preceded '-phi' are lost (compare the I_m2 bracket: "
                   "(1 + 2 v*_x) sin cos + (...) cos^2 + (...) sin^2). Reading keeps only the "
                   "visible terms; alternative: one or more terms missing"}}});

  ex qyi = -m * xI * ct * (v_x * (w_dd + bp * (x0 + e1)) - phi * (x0 + e1 + 2 * v_d))      // L1592
           + m * xI * st * (x0 + e1 + 2 * v_d) - (I2 + I3) * (v_x_d * thdd)                  // L1593
           - I2 * ((phi * v_x - phi * v_x_d + v_x_dd) * pow(ct, 2) + 2 * (2 * phi - w_x_d) * thdd * st * ct  // L1594
                   + (v_x - v_x_d) * st * ct + (w_x + bp + 2 * phi_d - w_x_d) * pow(st, 2) + 2 * thd * pow(st, 2))  // L1595
           - I3 * (pow(ct, 2) * (bp - phi * v_x + w_x + 2 * w_x * v_x_d + 2 * v_x * w_x_d + 2 * phi_d)  // L1596
                   - 2 * (2 * phi - w_x_d) * thd * st * ct + 2 * thd * pow(ct, 2) * (1 + v_x_d));  // L1602
  out.push_back({"5.33", "q_yi", qyi,
                 {{"\\bar{x}_{1}, \\bar{x}_{l}", "x_I", "misread subscripts"},
                  {"2 \\stackrel{\\rightharpoonup}{\\bar{v}}\\right]\\right]", "2*v_d", "'\\rightharpoonup' is a misread star; extra ']' is noise"},
                  {"-\\left(\\bar{I}_{m 2}+\\bar{I}_{m 3}\\right)\\left[\\stackrel{\\bar{v}}{, x}^{*} \\ddot{\\theta}_{G}\\right]",
                   "-(I_m2 + I_m3)*v_x_d*theta_G_dd",
                   "literal: a star on v_x and \\ddot on theta. Alternatives v_x*theta_G_dd (star "
                   "belonging to theta's double star), v_x_d*theta_G_d (5.34 prints "
                   "-(I_m2 + I_m3) w_x theta_G* for the analogous term)"},
                  {"\\left(\\phi \\bar{v}_{, x}-\\phi_{\\stackrel{v}{v}_{, x}^{*}}+\\bar{v}_{, x}^{* *}\\right) \\cos _{G}^{2}",
                   "(phi*v_x - phi*v_x_d + v_x_dd)*cos(theta_G)^2", "'\\cos_G^2' = cos^2 theta_G"},
                  {"+2\\left(2 \\phi-\\frac{\\stackrel{*}{w}_{w}^{w}}{}, x \\ddot{\\theta}_{G} \\sin \\theta_{G} \\cos \\theta_{G}",
                   "+2*(2*phi - w_x_d)*theta_G_dd*sin*cos",
                   "closing ')' lost after w*_x; \\ddot read literally as theta_G**. Alternative "
                   "theta_G_d: the I_m3 bracket (L1602) prints the same group with \\dot"},
                  {"\\left(\\bar{w}_{, x}+\\beta_{p}+2 \\stackrel{*}{\\phi}-\\frac{\\stackrel{*}{w}_{w}^{w}}{, x}\\right) \\sin ^{2} \\theta_{G}",
                   "(w_x + beta_p + 2*phi_d - w_x_d)*sin^2", "starred slope w*_x"},
                  {"2 \\bar{w}_{, x}{ }_{x}^{\\frac{*}{\\bar{v}}}, x+2 \\bar{v}_{, x} \\frac{x^{\\frac{\\omega}{w}}, x}{}+2 \\stackrel{*}{\\phi}\\right.\\right.",
                   "+2*w_x*v_x_d + 2*v_x*w_x_d + 2*phi_d)",
                   "garbled stars read as starred slopes; the group's closing ')' is lost at the "
                   "display break (L1596/L1602), reading closes it there; alternative: terms lost"},
                  {"2 \\dot{*}_{G} \\cos ^{2} \\theta_{G}\\left(1+\\stackrel{*}{v}_{v}^{x}\\right)",
                   "2*theta_G_d*cos^2*(1 + v_x_d)", "'\\dot{*}_G' = theta_G*; v*_x"}}});

  ex qzi = -m * xI * ct * (x0 + e1 + 2 * v_d) + m * xI * st * (phi * (x0 + e1))              // L1603
           - I2 * (v_x_dd * pow(ct, 2) - 2 * thd * st * ct + st * ct * (w_x_dd - 2 * phi_d - bp)  // L1604
                   + thd * pow(ct, 2) * (2 * w_x_d - 2 * phi)) - (I2 + I3) * (w_x * thd)         // L1605
           - I3 * (2 * thd * st * ct - st * ct * (w_x_dd - 2 * w_d - bp) + 2 * phi * thd * pow(ct, 2));  // L1611
  out.push_back({"5.34", "q_zi", qzi,
                 {{"\\right]++\\bar{m}", "+m", "doubled '+'"},
                  {"\\stackrel{*}{\\stackrel{*}{v}}, x^{x} \\cos ^{2} \\theta_{G}", "v_x_dd*cos^2", "v**_x"},
                  {"+\\sin \\theta_{G} \\cos \\theta_{G}{ }_{G}{ }^{* *}, x-2 \\dot{\\phi}-\\beta_{p}\\right)",
                   "+sin*cos*(w_x_dd - 2*phi_d - beta_p)",
                   "opening '(' and the base symbol of '{ }^{* *}, x' lost: read w**_x (a "
                   "double-starred slope); alternatives v_x_dd, theta_G_dd (the stray '_G')"},
                  {"2 \\frac{*}{w_{, x}}-2 \\phi", "2*w_x_d - 2*phi", "starred slope w*_x"},
                  {"-\\sin \\theta_{G} \\cos \\theta_{G}{ }^{* *}-2 \\stackrel{*}{w}-\\beta_{p}\\right)",
                   "-sin*cos*(w_x_dd - 2*w_d - beta_p)",
                   "opening '(' and the base of '{ }^{* *}' lost: read w**_x as in the I_m2 "
                   "bracket (L1604); '-2 w*' literal, alternatives -2*phi_d (as in L1604) or "
                   "-2*w_x_d"}}});
  return out;
}

}  // namespace hhc::derive
