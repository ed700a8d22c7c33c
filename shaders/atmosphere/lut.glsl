// The "lut" method (docs/atmosphere.md, "Per-frame view tables"): single scattering
// integrated along the actual ray, so it is exact in the sun's azimuth and in twilight, plus
// multiple scattering after Hillaire 2020 (a 2D table over altitude x sun zenith, second
// order with the infinite-series closure and a Lambert ground bounce). Three things use it:
//  - the multiple-scattering table, one texel per (height, sun angle): multiple_scattering_texel;
//  - the sky-view table, one per frame for the viewer's altitude and sun: sky_view_texel, and
//    sky_view_lookup for a pixel (the horizon lies on a texel boundary and is never
//    interpolated across; Rayleigh, Mie and multiple scattering are kept apart, and the
//    phase is applied per pixel);
//  - the aerial perspective of a segment to the ground: lut_march along the segment.
// Include it after atmosphere/evaluate.glsl (it uses the 2D transmittance table and the
// ray geometry from there). Like evaluate.glsl it also compiles as C++
// (atmosphere/src/lut.cpp), under the same rules: float literals with an f suffix, no
// struct constructors, no inout/out parameters, no arrays, callees before callers.
//
// Uniforms (atmosphere::LutUniforms, same names), besides evaluate.glsl's:
//   vec3  atmosphere_mie_extinction;          1/m at density 1
//   vec3  atmosphere_absorption_extinction;   1/m at the tent's peak (0: none)
//   float atmosphere_absorption_center_m, atmosphere_absorption_width_m;
//   float atmosphere_ground_albedo;           Lambert, for the multiple scattering's bounce
//   vec3  atmosphere_mie_g;                   Cornette-Shanks asymmetry per channel
//   int   atmosphere_multiple_scattering_on;  0: single scattering only (a shader compiled with
//                                             LUT_NO_MULTIPLE_SCATTERING has none at all)
//   ivec2 atmosphere_multiple_scattering_size;  (sun angle, height) texels of each of its 2 parts
//   int   atmosphere_multiple_scattering_shape;  1: the second order's angular shape (the
//                                             CPU's switch; a shader compiled with
//                                             LUT_MS_ISOTROPIC reads Psi_ms alone)
//   vec3  atmosphere_mie_legendre_1, atmosphere_mie_legendre_2;  Legendre moments chi_1, chi_2
//                                             of the Mie phase per channel
//   int   lut_steps;                          nodes per monotone piece of a ray (>= 2)
//   int   lut_uniform_nodes;                  1: the nodes evenly spaced in distance (a sky
//                                             ray from space: lut_view_node), 0: crowded
//   ivec2 sky_view_size;                      (azimuth, zenith) texels; zenith even
//   ivec2 sky_view_multiple_size;             the same for sky_view_multiple (fewer azimuths,
//                                             the same rows)
// Samplers (GL_LINEAR, GL_CLAMP_TO_EDGE, RGBA32F):
//   sampler2D atmosphere_multiple_scattering;  two parts side by side, each x = sun angle
//                                             (sqrt-crowded at the horizon), y = height:
//                                             [ln Psi_ms, m_xz | g_z, g_x, m_zz, m_xx]
//   sampler2D sky_view_rayleigh, sky_view_mie, sky_view_multiple;  x = azimuth, y = zenith
//                                             (sky_view_multiple: sky_view_multiple_size)
// Radiance is per unit sun irradiance (1/sr), as in evaluate.glsl.

#ifndef ORRERY_CPU
uniform vec3 atmosphere_mie_extinction;
uniform vec3 atmosphere_absorption_extinction;
uniform float atmosphere_absorption_center_m;
uniform float atmosphere_absorption_width_m;
uniform float atmosphere_ground_albedo;
uniform vec3 atmosphere_mie_g;
uniform int atmosphere_multiple_scattering_on;
uniform ivec2 atmosphere_multiple_scattering_size;
uniform int atmosphere_multiple_scattering_shape;
uniform vec3 atmosphere_mie_legendre_1;
uniform vec3 atmosphere_mie_legendre_2;
uniform int lut_steps;
uniform int lut_uniform_nodes;
uniform ivec2 sky_view_size;
uniform ivec2 sky_view_multiple_size;
uniform sampler2D atmosphere_multiple_scattering;
uniform sampler2D sky_view_rayleigh;
uniform sampler2D sky_view_mie;
uniform sampler2D sky_view_multiple;

// What a march accumulates: Rayleigh and Mie single scattering without their phase
// functions, multiple scattering (isotropic, complete), and the optical depth so far.
struct LutScattering {
  vec3 rayleigh;
  vec3 mie;
  vec3 multiple;
  vec3 optical_depth;
};
#endif

// The sources a march integrates: the sun (sky and aerial perspective), or for the
// multiple-scattering table the sun with an isotropic phase and a unit source (f_ms); the
// sun's single scattering alone (the sky view's first two tables: no Psi_ms lookup), or its
// multiple scattering alone (the sky view's multiple table: no sun transmittance lookup).
#ifdef ORRERY_CPU
static constexpr int kLutSourceSun = 0;
static constexpr int kLutSourceTransfer = 1;
static constexpr int kLutSourceSunSingle = 2;
static constexpr int kLutSourceSunMultiple = 3;
#else
const int kLutSourceSun = 0;
const int kLutSourceTransfer = 1;
const int kLutSourceSunSingle = 2;
const int kLutSourceSunMultiple = 3;
#endif

LutScattering lut_zero() {
  LutScattering s;
  s.rayleigh = vec3(0.0f);
  s.mie = vec3(0.0f);
  s.multiple = vec3(0.0f);
  s.optical_depth = vec3(0.0f);
  return s;
}

// Densities at an altitude above the bottom radius: x = Rayleigh, y = Mie (exp(-h / H), 1 at the bottom), z = the
// absorber's tent (1 at its centre, 0 at centre -+ width / 2).
vec3 lut_density(float altitude) {
  float h = max(altitude, 0.0f);
  float a = 0.0f;
  if (atmosphere_absorption_width_m > 0.0f)
    a = max(1.0f - abs(h - atmosphere_absorption_center_m) / (0.5f * atmosphere_absorption_width_m), 0.0f);
  return vec3(exp(-h / atmosphere_rayleigh_scale_height_m), exp(-h / atmosphere_mie_scale_height_m), a);
}
vec3 lut_extinction(vec3 density) {
  return atmosphere_rayleigh_scattering * density.x + atmosphere_mie_extinction * density.y +
         atmosphere_absorption_extinction * density.z;
}

// Near-ground precision: the viewer's altitude h is passed beside its radius r (r alone is
// 0.5 m coarse in float at Earth's radius), and everything that depends on r - r_bottom is
// computed from h, so a viewer 2 m up is as exact as one at 2 km.
float lut_above(float h) { return h * (2.0f * atmosphere_bottom_radius_m + h); }  // r^2 - rb^2
bool lut_hits_ground(float r, float h, float mu) { return mu < 0.0f && r * r * mu * mu >= lut_above(h); }
float lut_distance_to_ground(float r, float h, float mu) {
  float above = lut_above(h);
  float root = safe_sqrt(r * r * mu * mu - above);
  return max(above, 0.0f) / max(-r * mu + root, 1e-30f);
}
// Altitude at distance t along the ray, without subtracting two planet-sized numbers.
float lut_altitude_at(float r, float h, float mu, float t) {
  float r_t = sqrt(t * t + 2.0f * r * mu * t + r * r);
  return (t * t + 2.0f * r * mu * t + lut_above(h)) / (r_t + atmosphere_bottom_radius_m);
}

// One interval of length h of a function f that is exponential between its end values fa
// and fb, with k = ln(fb / fa) known in closed form (no logarithm): x = its integral, y = the
// weight of the far end in the integral of f * g for a g linear over the interval (f's
// centroid, as a fraction of h). The series where k is near 0.
vec2 lut_exp_interval(float fa, float fb, float k, float h) {
  if (abs(k) > 1e-3f) return vec2(h * (fb - fa) / k, fb / (fb - fa) - 1.0f / k);
  return vec2(0.5f * h * (fa + fb), 0.5f + k / 12.0f);
}

// ---- Multiple-scattering table (x = sun angle, y = height) ----
// x: the sun's zenith cosine through u = (1 + sign(mu_s) sqrt|mu_s|) / 2, crowding texels at
// the horizon, where Psi_ms turns from daylight to shadow over a few degrees; Psi_ms is stored
// as its logarithm, so that the lookup between two texels of a falling exponential is not
// their linear mean (linear in mu_s over [-1, 1] and linear in value, a twilight sky was up to
// 2x too bright in its multiple part, the sun at the horizon 15 %; BENCHMARKS.md). y: height,
// linear. The two parts lie side by side in one texture (one texture unit for a host); a
// lookup stays between the texel centres of its own part, so parts never blend.
float multiple_scattering_u(float mu_s) {
  float m = clamp_cosine(mu_s);
  return 0.5f + 0.5f * (m < 0.0f ? -1.0f : 1.0f) * sqrt(abs(m));
}
float multiple_scattering_mu_s(float u) {  // the inverse: a texel's sun cosine
  float x = 2.0f * u - 1.0f;
  return (x < 0.0f ? -1.0f : 1.0f) * x * x;
}
// The height coordinate (what a lookup at radius r owes to r alone: a march's node
// computes it once, LutViewNode::ms_v), and the lookup's coordinates in part 0 or 1.
float multiple_scattering_v(float r) {
  float u_h = clamp((r - atmosphere_bottom_radius_m) / (atmosphere_top_radius_m - atmosphere_bottom_radius_m), 0.0f, 1.0f);
  return texel_coord(u_h, atmosphere_multiple_scattering_size.y);
}
vec2 multiple_scattering_uv_at(float ms_v, float mu_s, int part) {
  float u = (float(part) + texel_coord(clamp(multiple_scattering_u(mu_s), 0.0f, 1.0f),
                                       atmosphere_multiple_scattering_size.x)) / 2.0f;
  return vec2(u, ms_v);
}

// Psi_ms seen along a view ray at a point: the radiance of orders >= 2 per unit sun
// irradiance and unit scattering coefficient, for the Rayleigh and the Mie scatterers apart.
// Hillaire 2020 scatters it isotropically. Here its second order L_2 keeps its angular shape:
// the first-order radiance arriving at the point has the first and second moments f = F / E
// and n = M / E (E its integral over the sphere; F, M of the direction and its outer product;
// the local frame is z up and x towards the sun's azimuth, so f_y = n_xy = n_yz = 0), and a
// phase with Legendre moments chi_l scatters it into the view direction v as
//   J(v) / J_iso = 1 + 3 chi_1 f . v + (5 chi_2 / 2) (3 v.n.v - 1) + (higher l, dropped).
// Rayleigh: chi_1 = 0, chi_2 = 1 / 10, exact. Cornette-Shanks Mie: its own chi_1, chi_2
// (uniforms), the series cut after l = 2. The orders >= 3 stay isotropic, so with s = L_2 /
// Psi_ms (the second order's share; one for the three channels, their sums' ratio: per
// channel measured the same) the table holds g = s f and the traceless m = s (3 n - I)
// (m_yy = -m_zz - m_xx; v.v = 1 turns s (3 v.n.v - 1) into v.m.v), and
//   Psi(v) = Psi_ms (1 + 3 chi_1 g.v + (5 chi_2 / 2) v.m.v), clamped at 0.
// mu_v: the view direction's zenith cosine at the point (along the ray, away from the
// viewer); nu: its cosine with the sun.
struct LutMultiple {
  vec3 rayleigh;
  vec3 mie;
};
#ifndef ORRERY_CPU
// exp of the table's ln Psi_ms. On the CPU one routine for a value and for four lanes
// (glsl_cpu.h), so that the sky view's four azimuths at once get a march's bits.
vec3 exp_psi(vec3 x) { return exp(x); }
#endif
// The Mie phase's terms beyond l = 2 for light arriving as a Henyey-Greenstein lobe: the
// series sum_{l >= 3} (2 l + 1) G^l P_l(nu) of a lobe of parameter G, i.e. 4 pi HG(nu; G)
// less its l <= 2 terms (multiple_scattering_toward_at's forward lobe).
float lut_lobe_tail(float G, float nu) {
  float den = max(1.0f + G * G - 2.0f * G * nu, 1e-7f);
  return (1.0f - G * G) / (den * sqrt(den)) - 1.0f - 3.0f * G * nu - 2.5f * G * G * (3.0f * nu * nu - 1.0f);
}
LutMultiple multiple_scattering_toward_at(float ms_v, float mu_s, float mu_v, float nu) {
  LutMultiple o;
  o.rayleigh = vec3(0.0f);
  o.mie = vec3(0.0f);
#if defined(LUT_NO_MULTIPLE_SCATTERING) && !defined(ORRERY_CPU)
  return o;  // a shader variant without it (no lookup is compiled in)
#endif
  if (atmosphere_multiple_scattering_on == 0) return o;
  vec4 a = textureLod(atmosphere_multiple_scattering, multiple_scattering_uv_at(ms_v, mu_s, 0), 0.0f);
  vec3 psi = exp_psi(vec3(a));
  o.rayleigh = psi;
  o.mie = psi;
#if defined(LUT_MS_ISOTROPIC) && !defined(ORRERY_CPU)
  return o;  // a shader variant with Hillaire's isotropic closure (one lookup)
#endif
  if (atmosphere_multiple_scattering_shape == 0) return o;
  vec4 b = textureLod(atmosphere_multiple_scattering, multiple_scattering_uv_at(ms_v, mu_s, 1), 0.0f);
  float m_s = clamp_cosine(mu_s);
  float mu = clamp_cosine(mu_v);
  float sin_s = safe_sqrt((1.0f - m_s) * (1.0f + m_s));
  float vx = sin_s > 1e-4f ? clamp((nu - mu * m_s) / sin_s, -1.0f, 1.0f) : 0.0f;
  float vy2 = max(1.0f - mu * mu - vx * vx, 0.0f);
  float m_xz = a.w, g_z = b.x, g_x = b.y, m_zz = b.z, m_xx = b.w;
  float vmv = m_zz * mu * mu + m_xx * vx * vx - (m_zz + m_xx) * vy2 + 2.0f * m_xz * mu * vx;
  float gv = g_z * mu + g_x * vx;
  o.rayleigh = psi * max(1.0f + 0.25f * vmv, 0.0f);
  // The forward lobe beyond l = 2: the arriving light's moments about the sun, P1 and P2,
  // read as an isotropic part plus a Henyey-Greenstein lobe around the sun, w gamma^l;
  // gamma = P2 / P1, w = P1 / gamma (the share s included). The Mie phase scatters the lobe
  // into one of about chi_1 gamma (chi_l ~ chi_1^l), whose terms beyond l = 2 the series
  // above leaves out: most of the dust's forward peak in its orders >= 2.
  float lobe_p1 = g_x * sin_s + g_z * m_s;
  float lobe_p2 = 0.5f * (m_xx * sin_s * sin_s + m_zz * m_s * m_s + 2.0f * m_xz * sin_s * m_s);
  float lobe_gamma = 0.0f, lobe_w = 0.0f;
  if (lobe_p1 > 0.0f && lobe_p2 > 0.0f) {
    lobe_gamma = min(lobe_p2 / lobe_p1, 0.9f);
    lobe_w = lobe_p1 / lobe_gamma;
  }
#if defined(LUT_MIE_GREY) && !defined(ORRERY_CPU)
  // One Mie g for the three channels (the renderer's variant for such parameters): one tail.
  vec3 tail = vec3(lut_lobe_tail(atmosphere_mie_legendre_1.x * lobe_gamma, nu));
#else
  vec3 tail = vec3(lut_lobe_tail(atmosphere_mie_legendre_1.x * lobe_gamma, nu),
                   lut_lobe_tail(atmosphere_mie_legendre_1.y * lobe_gamma, nu),
                   lut_lobe_tail(atmosphere_mie_legendre_1.z * lobe_gamma, nu));
#endif
  o.mie = psi * max(vec3(1.0f) + 3.0f * gv * atmosphere_mie_legendre_1 + 2.5f * vmv * atmosphere_mie_legendre_2 +
                        tail * lobe_w,
                    vec3(0.0f));
  return o;
}
LutMultiple multiple_scattering_toward(float r, float mu_s, float mu_v, float nu) {
  return multiple_scattering_toward_at(multiple_scattering_v(r), mu_s, mu_v, nu);
}

// One node of lut_integrate's march, what it does not owe to the sun: its place, its air,
// the view transmittance up to it and the weights of the interval before it. The CPU's sky
// view computes these once per row for all of its azimuths (sky_view_row).
struct LutViewNode {
  float t;
  float h_t;     // altitude
  float r_t;     // radius
  float mu_v;    // the view direction's zenith cosine there (along the ray, away from the viewer)
  vec3 dens;     // lut_density
  SunAtRadius sun_r;  // what the sun's transmittance and Psi_ms owe to r_t alone, computed
  float ms_v;         // once whatever the sun's direction (lut_sun_node)
  vec3 tau;      // optical depth from the ray's start
  vec3 view_t;   // exp(-tau)
  vec3 ray_w;    // the interval before the node (node 0 of a piece: unused): the Rayleigh and
  vec3 mie_w;    // Mie weights (scattering times the integral of T * density) and the
  vec3 ray_c;    // centroids at which the smooth factors are blended
  vec3 mie_c;
};
// The state before node 0 of a piece [t_a, ...] whose optical depth so far is tau.
LutViewNode lut_view_start(float t_a, vec3 tau) {
  LutViewNode v;
  v.t = t_a;
  v.h_t = 0.0f;
  v.r_t = 0.0f;
  v.mu_v = 0.0f;
  v.dens = vec3(0.0f);
  v.sun_r = sun_at_no_radius();
  v.ms_v = 0.0f;
  v.tau = tau;
  v.view_t = vec3(0.0f);
  v.ray_w = vec3(0.0f);
  v.mie_w = vec3(0.0f);
  v.ray_c = vec3(0.0f);
  v.mie_c = vec3(0.0f);
  return v;
}
// Node i of n of the piece [t_a, t_b] of the ray (r, h, mu), crowded towards the denser
// end, after prev (node i - 1, or lut_view_start). Per interval and channel, the view
// transmittance times each density is integrated as an exponential (its logarithm,
// -tau - h / H, is known at both ends); the optical depth integrates the Rayleigh and Mie
// densities as exponentials and the absorber's tent as linear.
LutViewNode lut_view_node(LutViewNode prev, float r, float h, float mu, float t_a, float t_b, bool dense_at_end,
                          int i, int n) {
  float hr = atmosphere_rayleigh_scale_height_m;
  float hm = atmosphere_mie_scale_height_m;
  float s = float(i) / float(n);
  // Crowded towards the denser end (density falls exponentially along a monotone piece), or
  // evenly spaced for a sky ray from space (lut_uniform_nodes): its density peaks smoothly
  // at the tangent point, a Gaussian of width sqrt(R H) in distance, where the crowding put
  // too many nodes and too few on the flanks. Measured against the exact reference
  // (bench_figure4_reference --space-steps N, earth_space's sky, median / p99): crowded,
  // 24 nodes 0.177 / 0.45 %, 12 nodes 0.451 / 1.85 %; even, 24 nodes 0.125 / 0.23 %, 16
  // nodes 0.202 / 0.38 %, 12 nodes 0.297 / 0.78 %. Even nodes everywhere made the sky from
  // inside and the ground's segments worse (alps_sunrise's sky 0.23 -> 1.19 %).
  float w = lut_uniform_nodes != 0 ? s : (dense_at_end ? 1.0f - (1.0f - s) * (1.0f - s) : s * s);
  LutViewNode v = prev;
  v.t = i == n ? t_b : t_a + (t_b - t_a) * w;
  v.h_t = max(lut_altitude_at(r, h, mu, v.t), 0.0f);
  v.r_t = clamp_radius(atmosphere_bottom_radius_m + v.h_t);
  v.mu_v = clamp_cosine((r * mu + v.t) / v.r_t);
  v.dens = lut_density(v.h_t);
  v.sun_r = sun_at_radius(v.r_t);
  v.ms_v = multiple_scattering_v(v.r_t);
  vec3 dtau = vec3(0.0f);
  float dt = v.t - prev.t;
  if (i > 0) {
    vec2 ray_i = lut_exp_interval(prev.dens.x, v.dens.x, -(v.h_t - prev.h_t) / hr, dt);
    vec2 mie_i = lut_exp_interval(prev.dens.y, v.dens.y, -(v.h_t - prev.h_t) / hm, dt);
    float abs_i = 0.5f * dt * (prev.dens.z + v.dens.z);
    dtau = atmosphere_rayleigh_scattering * ray_i.x + atmosphere_mie_extinction * mie_i.x +
           atmosphere_absorption_extinction * abs_i;
    v.tau = prev.tau + dtau;
  }
  v.view_t = exp(-v.tau);
  if (i > 0) {
    // Per channel c: f = T_c * density, ln f changes by -dtau_c - dh / H over the interval.
    float kr = -(v.h_t - prev.h_t) / hr;
    float km = -(v.h_t - prev.h_t) / hm;
    vec2 r0 = lut_exp_interval(prev.view_t.x * prev.dens.x, v.view_t.x * v.dens.x, kr - dtau.x, dt);
    vec2 r1 = lut_exp_interval(prev.view_t.y * prev.dens.x, v.view_t.y * v.dens.x, kr - dtau.y, dt);
    vec2 r2 = lut_exp_interval(prev.view_t.z * prev.dens.x, v.view_t.z * v.dens.x, kr - dtau.z, dt);
    vec2 m0 = lut_exp_interval(prev.view_t.x * prev.dens.y, v.view_t.x * v.dens.y, km - dtau.x, dt);
    vec2 m1 = lut_exp_interval(prev.view_t.y * prev.dens.y, v.view_t.y * v.dens.y, km - dtau.y, dt);
    vec2 m2 = lut_exp_interval(prev.view_t.z * prev.dens.y, v.view_t.z * v.dens.y, km - dtau.z, dt);
    v.ray_w = atmosphere_rayleigh_scattering * vec3(r0.x, r1.x, r2.x);
    v.mie_w = atmosphere_mie_scattering * vec3(m0.x, m1.x, m2.x);
    v.ray_c = vec3(r0.y, r1.y, r2.y);
    v.mie_c = vec3(m0.y, m1.y, m2.y);
  }
  return v;
}
// What a node owes to the sun (sun: mu_s, nu at the ray's start r): the sun's transmittance
// and Psi_ms (or 1) for the Rayleigh and the Mie scatterer; 0 for a part the source leaves
// out.
struct LutSunNode {
  vec3 sun;
  vec3 ms;
  vec3 msm;
};
LutSunNode lut_sun_node(LutViewNode v, float r, float mu_s, float nu, int source) {
  LutSunNode o;
  float mu_s_t = clamp_cosine((r * mu_s + v.t * nu) / v.r_t);
  o.sun = vec3(0.0f);
  if (source != kLutSourceSunMultiple) o.sun = transmittance_to_sun_at(v.sun_r, mu_s_t);
  o.ms = vec3(1.0f);
  o.msm = vec3(1.0f);
  if (source == kLutSourceSunSingle) {
    o.ms = vec3(0.0f);
    o.msm = vec3(0.0f);
  } else if (source != kLutSourceTransfer) {
    LutMultiple m = multiple_scattering_toward_at(v.ms_v, mu_s_t, v.mu_v, nu);
    o.ms = m.rayleigh;
    o.msm = m.mie;
  }
  return o;
}
// The interval before node v onto acc: the smooth factors (the sun's transmittance, Psi_ms)
// weighted by the integrand's centroid between the two nodes' values; the parts the source
// has.
LutScattering lut_add_interval(LutScattering acc, LutViewNode v, LutSunNode a, LutSunNode b, int source) {
  if (source != kLutSourceSunMultiple) {
    acc.rayleigh += v.ray_w * mix(a.sun, b.sun, v.ray_c);
    acc.mie += v.mie_w * mix(a.sun, b.sun, v.mie_c);
  }
  if (source != kLutSourceSunSingle)
    acc.multiple += v.ray_w * mix(a.ms, b.ms, v.ray_c) + v.mie_w * mix(a.msm, b.msm, v.mie_c);
  return acc;
}

// Integrates [t_a, t_b] of the ray (r, mu) (sun: mu_s, nu) into acc, with `steps`
// intervals crowded towards the denser (lower) end (lut_view_node), the sun's part per
// node (lut_sun_node) and the sums per interval (lut_add_interval).
LutScattering lut_integrate(LutScattering acc, float r, float h, float mu, float mu_s, float nu, float t_a,
                            float t_b, bool dense_at_end, int source, int steps) {
  if (t_b - t_a <= 0.0f) return acc;
  int n = max(steps, 2);
  LutViewNode prev = lut_view_start(t_a, acc.optical_depth);
  LutSunNode sun_prev;
  sun_prev.sun = vec3(0.0f);
  sun_prev.ms = vec3(0.0f);
  sun_prev.msm = vec3(0.0f);
  for (int i = 0; i <= n; ++i) {
    LutViewNode v = lut_view_node(prev, r, h, mu, t_a, t_b, dense_at_end, i, n);
    LutSunNode sn = lut_sun_node(v, r, mu_s, nu, source);
    if (i > 0) acc = lut_add_interval(acc, v, sun_prev, sn, source);
    prev = v;
    sun_prev = sn;
  }
  acc.optical_depth = prev.tau;
  return acc;
}

// Where the ray (r, mu) crosses the boundary of the planet's shadow cylinder (point sun
// along (mu_s, nu)): the smaller (x) and larger (y) root, or -1 where there is none.
vec2 lut_shadow_crossings(float r, float mu, float mu_s, float nu) {
  float rb = atmosphere_bottom_radius_m;
  float a = (1.0f - nu) * (1.0f + nu);
  float b = 2.0f * r * (mu - mu_s * nu);
  float sin_s = safe_sqrt((1.0f - mu_s) * (1.0f + mu_s));
  float c = (r * sin_s - rb) * (r * sin_s + rb);
  float disc = b * b - 4.0f * a * c;
  if (a < 1e-6f || disc < 0.0f) return vec2(-1.0f);
  float q = -0.5f * (b + (b >= 0.0f ? 1.0f : -1.0f) * sqrt(disc));
  float t0 = q / a;
  float t1 = abs(q) > 0.0f ? c / q : t0;
  return vec2(min(t0, t1), max(t0, t1));
}

// Integrates [t0, end] of the ray onto acc in at most max_pieces parts, split where the
// density stops being monotone (at `turn`: the ray's lowest point, or where it enters the
// ground; and at `leave`, where it leaves the ground, or -1) and at the planet's shadow's
// edges, so that each part's density is monotone and the shadow's edge falls on a node;
// `steps` intervals per part.
// The end of the piece that starts at t (k of max_pieces): the first of turn, leave and the
// shadow's crossings more than eps beyond t, else end.
float lut_piece_end(float t, float end, float turn, float leave, vec2 shadow, float eps, int k, int max_pieces) {
  float next = end;
  if (turn > t + eps && turn < next) next = turn;
  if (leave > t + eps && leave < next) next = leave;
  if (shadow.x > t + eps && shadow.x < next) next = shadow.x;
  if (shadow.y > t + eps && shadow.y < next) next = shadow.y;
  if (k == max_pieces - 1) next = end;
  return next;
}
LutScattering lut_march_pieces(LutScattering acc, float r, float h, float mu, float mu_s, float nu, float t0,
                               float end, float turn, float leave, int source, int steps, int max_pieces) {
  vec2 shadow = lut_shadow_crossings(r, mu, mu_s, nu);
  float eps = 1e-4f * end;
  float t = t0;
  for (int k = 0; k < max_pieces; ++k) {
    if (t >= end) break;
    float next = lut_piece_end(t, end, turn, leave, shadow, eps, k, max_pieces);
    bool descending = mu < 0.0f && next <= turn + eps;
    acc = lut_integrate(acc, r, h, mu, mu_s, nu, t, next, descending, source, steps);
    t = next;
  }
  return acc;
}

// Adds the piece [t0, t1] of the ray from r (altitude h; inside the atmosphere) to acc,
// clipped to where the ray meets the ground or leaves the atmosphere, with `steps`
// intervals per part (split at the ray's lowest point and the shadow's edges).
LutScattering lut_march_between_steps(LutScattering acc, float r, float h, float mu, float mu_s, float nu, float t0,
                                      float t1, int source, int steps) {
  bool g = lut_hits_ground(r, h, mu);
  float end = min(g ? lut_distance_to_ground(r, h, mu) : distance_to_top(r, mu), t1);
  if (end <= t0) return acc;
  float lowest = mu < 0.0f ? min(-r * mu, end) : 0.0f;
  return lut_march_pieces(acc, r, h, mu, mu_s, nu, t0, end, lowest, -1.0f, source, steps, 4);
}
// The same with lut_steps intervals per piece.
LutScattering lut_march_between(LutScattering acc, float r, float h, float mu, float mu_s, float nu, float t0,
                                float t1, int source) {
  return lut_march_between_steps(acc, r, h, mu, mu_s, nu, t0, t1, source, lut_steps);
}

// The aerial-perspective volume's columns inside the atmosphere: like lut_march_between,
// but a ray that meets the ground goes on under it, through air of the ground's density
// (the altitude held at 0), until t1 or the far side of the atmosphere. A pixel on the
// ground at distance d reads its neighbouring columns at the same d; the neighbours whose
// rays met the ground before d then hold a smooth continuation of the segment's in-scatter
// rather than stopping at their own ground (which left the far ground 1-5 % dark against
// the reference: the in-scatter to the ground bends over towards the horizon, and a blend
// of the neighbours' whole paths undershoots it). The parts split where the ray enters
// and leaves the ground (or at its lowest point above it) and at the shadow's edges.
LutScattering lut_march_through_ground(LutScattering acc, float r, float h, float mu, float mu_s, float nu,
                                       float t0, float t1, int source) {
  bool g = lut_hits_ground(r, h, mu);
  float end = min(distance_to_top(r, mu), t1);
  if (end <= t0) return acc;
  float enter = g ? lut_distance_to_ground(r, h, mu) : (mu < 0.0f ? min(-r * mu, end) : 0.0f);
  float leave = g ? -r * mu + safe_sqrt(r * r * mu * mu - lut_above(h)) : -1.0f;
  return lut_march_pieces(acc, r, h, mu, mu_s, nu, t0, end, enter, leave, source, lut_steps, 5);
}

// Single (and multiple) scattering along the ray from r (altitude h; inside the atmosphere) for d
// metres (d < 0: to the ground or out of the atmosphere).
LutScattering lut_march(float r, float h, float mu, float mu_s, float nu, float d, int source) {
  return lut_march_between(lut_zero(), r, h, mu, mu_s, nu, 0.0f, d >= 0.0f ? d : 3.0e38f, source);
}

// ---- Phase functions, per pixel (normalised per steradian) ----
float lut_rayleigh_phase(float nu) {
  const float pi = 3.14159265358979f;
  return 3.0f / (16.0f * pi) * (1.0f + nu * nu);
}
float lut_mie_phase1(float g, float nu) {
  const float pi = 3.14159265358979f;
  float g2 = g * g;
  float denom = max(1.0f + g2 - 2.0f * g * nu, 1e-7f);
  return 3.0f / (8.0f * pi) * (1.0f - g2) * (1.0f + nu * nu) / ((2.0f + g2) * denom * sqrt(denom));
}
vec3 lut_mie_phase(float nu) {
#if defined(LUT_MIE_GREY) && !defined(ORRERY_CPU)
  return vec3(lut_mie_phase1(atmosphere_mie_g.x, nu));  // one g for the three channels
#else
  return vec3(lut_mie_phase1(atmosphere_mie_g.x, nu), lut_mie_phase1(atmosphere_mie_g.y, nu),
              lut_mie_phase1(atmosphere_mie_g.z, nu));
#endif
}

#ifdef ORRERY_CPU
// ---- CPU only: marches that share a ray ----
// The marches lut_march_between_steps(lut_zero(), r, h, mu, mu_s0[i], nus[i], 0, 3e38, source,
// steps) of count directions that share the ray (r, h, mu) and differ only in the sun: its
// cosine mu_s0[i] at r and nus[i] with the ray. A sky-view row's azimuths are such a fan, as
// are the azimuths of each zenith of the multiple-scattering texel and of the ground's sky
// irradiance. Along the ray, the view nodes (lut_view_node: the nodes, their air, the view
// transmittance, the intervals' weights) do not depend on the sun. They are the same for
// every direction whose pieces are the same, i.e. whose ray has no edge of the planet's
// shadow inside it (lut_march_pieces splits there). So they are computed once. Each such
// direction adds only its sun's part (lut_sun_node, lut_add_interval), in lut_integrate's
// own order, four at once (lut_fan_sun_parts in atmosphere/src/lut_fan_lanes.h: the same
// operations lane by lane), so its values are the same to the bit
// (Lut.SkyViewRowsAreTheTexelsMarches, Lut.MultipleScatteringFansAreTheMarches). The other
// directions march alone. Change lut_sun_node or lut_add_interval, and change the lanes too.
// The piece boundaries lut_march_pieces lays on [t0, end], at most max_pieces + 1 of them,
// and whether each piece descends. Returns the number of pieces.
int lut_piece_bounds(float mu, float t0, float end, float turn, float leave, vec2 shadow, int max_pieces,
                     float* bounds, bool* descending) {
  float eps = 1e-4f * end;
  float t = t0;
  int count = 0;
  bounds[0] = t0;
  for (int k = 0; k < max_pieces; ++k) {
    if (t >= end) break;
    float next = lut_piece_end(t, end, turn, leave, shadow, eps, k, max_pieces);
    descending[count] = mu < 0.0f && next <= turn + eps;
    bounds[++count] = next;
    t = next;
  }
  return count;
}
// The view nodes a fan's directions share: lut_march_between_steps' bounds for the whole
// ray, and per piece (lut_integrate's, without the sun) its n + 1 nodes.
struct LutFan {
  float r, h, mu, end, lowest;
  int n, pieces;
  float bounds[5];
  bool used[4];
  std::vector<LutViewNode> nodes;
  vec3 tau_end;
};
LutFan lut_fan_nodes(float r, float h, float mu, int steps) {
  LutFan f;
  f.r = r;
  f.h = h;
  f.mu = mu;
  bool g = lut_hits_ground(r, h, mu);
  f.end = min(g ? lut_distance_to_ground(r, h, mu) : distance_to_top(r, mu), 3.0e38f);
  f.lowest = mu < 0.0f ? min(-r * mu, f.end) : 0.0f;
  for (int p = 0; p < 5; ++p) f.bounds[p] = 0.0f;
  bool desc[4] = {false, false, false, false};
  f.pieces = f.end <= 0.0f ? 0 : lut_piece_bounds(mu, 0.0f, f.end, f.lowest, -1.0f, vec2(-1.0f), 4, f.bounds, desc);
  // Pieces of no length are skipped, as lut_integrate does.
  f.n = max(steps, 2);
  f.nodes.resize(static_cast<std::size_t>(f.pieces) * static_cast<std::size_t>(f.n + 1));
  f.tau_end = vec3(0.0f);
  for (int p = 0; p < 4; ++p) f.used[p] = false;
  for (int p = 0; p < f.pieces; ++p) {
    if (f.bounds[p + 1] - f.bounds[p] <= 0.0f) continue;
    f.used[p] = true;
    LutViewNode prev = lut_view_start(f.bounds[p], f.tau_end);
    for (int i = 0; i <= f.n; ++i) {
      prev = lut_view_node(prev, r, h, mu, f.bounds[p], f.bounds[p + 1], desc[p], i, f.n);
      f.nodes[static_cast<std::size_t>(p) * static_cast<std::size_t>(f.n + 1) + static_cast<std::size_t>(i)] = prev;
    }
    f.tau_end = prev.tau;
  }
  return f;
}
// The fan's count directions (sun cosine mu_s0[i] at r, cosine nus[i] with the ray) into out.
void lut_fan_directions(const LutFan& f, const float* mu_s0, const float* nus, int count, int source,
                        LutScattering* out) {
  // The directions with the shared pieces, their cosines with the sun and their sun cosines
  // at r: their sun parts are summed four at once (lut_fan_sun_parts,
  // atmosphere/src/lut_fan_lanes.h).
  std::vector<int> lit(static_cast<std::size_t>(count));
  std::vector<float> lit_nu(static_cast<std::size_t>(count)), lit_mu_s0(static_cast<std::size_t>(count));
  int lit_count = 0;
  for (int i = 0; i < count; ++i) {
    // Its pieces: the shared ones unless a shadow edge splits them.
    float bounds[5] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    bool desc[4] = {false, false, false, false};
    int pieces = f.end <= 0.0f ? 0
                               : lut_piece_bounds(f.mu, 0.0f, f.end, f.lowest, -1.0f,
                                                  lut_shadow_crossings(f.r, f.mu, mu_s0[i], nus[i]), 4, bounds, desc);
    bool same = pieces == f.pieces;
    for (int p = 0; same && p <= pieces; ++p) same = bounds[p] == f.bounds[p];
    if (!same) {
      out[i] = lut_march_between_steps(lut_zero(), f.r, f.h, f.mu, mu_s0[i], nus[i], 0.0f, 3.0e38f, source, f.n);
      continue;
    }
    lit[static_cast<std::size_t>(lit_count)] = i;
    lit_nu[static_cast<std::size_t>(lit_count)] = nus[i];
    lit_mu_s0[static_cast<std::size_t>(lit_count)] = mu_s0[i];
    ++lit_count;
  }
  // Each one: lut_sun_node at every node of the used pieces and lut_add_interval between
  // them, in lut_integrate's order, onto lut_zero().
  lut_fan_sun_parts(f.nodes.data(), f.pieces, f.used, f.n, f.r, lit_count, lit.data(), lit_nu.data(), lit_mu_s0.data(),
                    f.tau_end, source, out);
}
void lut_march_fan(float r, float h, float mu, const float* mu_s0, const float* nus, int count, int source, int steps,
                   LutScattering* out) {
  lut_fan_directions(lut_fan_nodes(r, h, mu, steps), mu_s0, nus, count, source, out);
}
#endif

// ---- Multiple-scattering texel (Hillaire 2020, section 5.5, with the second order's shape) ----
// Built on the CPU only (atmosphere/src/lut.cpp) and uploaded; the GPU reads it through
// multiple_scattering_toward. At (r, mu_s), over 96 directions (16 zenith strata crowded
// towards the horizon, where the first-order sky is brightest and changes fastest, x 6
// azimuths, each weighted by its solid angle; the weights sum to 4 pi):
//  - the first-order radiance arriving from each direction: the sun's light scattered once
//    with the real phase functions, and where the direction meets the ground, the ground as a
//    Lambert reflector of atmosphere_ground_albedo under the sun and under the first-order
//    sky (atmosphere_ground_sky_irradiance, a 1D table of the sun cosine at the ground);
//  - L_2 = its mean (isotropic second scattering) and its moments f and n, stored as g and
//    m (see multiple_scattering_toward);
//  - the transfer f_ms: the mean of the light a unit isotropic source sends back, the
//    ground's bounce of it included (atmosphere_ground_transfer: the cosine-weighted mean at
//    the ground); Psi_ms = L_2 / (1 - f_ms) sums every further order.
// Without the ground's sky light and its bounce in f_ms, Earth's multiple part was ~8 % low
// against the Monte Carlo reference; with an isotropic second scattering, horizontal views
// were 10 % low and views up 10-27 % high (BENCHMARKS.md).
#ifdef ORRERY_CPU
struct LutMultipleTexel {
  vec3 psi;       // Psi_ms
  vec4 shape;     // g_z, g_x, m_zz, m_xx (multiple_scattering_toward; shared by the channels)
  float m_xz;
};
// The ground's irradiance from the first-order sky (per unit sun irradiance) for the sun at
// zenith cosine mu_s: the upper hemisphere of single-scattered radiance, cosine weighted,
// 16 strata uniform in the cosine x 8 azimuths.
vec3 ground_sky_irradiance_texel(float mu_s) {
  const float pi = 3.14159265358979f;
  float r = atmosphere_bottom_radius_m;
  float sin_s = safe_sqrt((1.0f - mu_s) * (1.0f + mu_s));
  vec3 e = vec3(0.0f);
  for (int i = 0; i < 16; ++i) {
    float mu = (float(i) + 0.5f) / 16.0f;
    float sin_v = safe_sqrt((1.0f - mu) * (1.0f + mu));
    float nus[8], mu_s0[8];
    LutScattering fan[8];  // lut_march(r, 0, mu, mu_s, nu, -1, kLutSourceSun) each
    for (int j = 0; j < 8; ++j) {
      nus[j] = mu * mu_s + sin_v * sin_s * cos(2.0f * pi * (float(j) + 0.5f) / 8.0f);
      mu_s0[j] = mu_s;
    }
    if (lut_fan_marches) lut_march_fan(r, 0.0f, mu, mu_s0, nus, 8, kLutSourceSun, lut_steps, fan);
    else for (int j = 0; j < 8; ++j) fan[j] = lut_march(r, 0.0f, mu, mu_s0[j], nus[j], -1.0f, kLutSourceSun);
    for (int j = 0; j < 8; ++j) {
      float nu = nus[j];
      LutScattering s = fan[j];
      vec3 l = s.rayleigh * lut_rayleigh_phase(nu) + s.mie * lut_mie_phase(nu);
      e += l * (mu * (1.0f / 16.0f) * (2.0f * pi / 8.0f));
    }
  }
  return e;
}
// The cosine-weighted mean, over the upper hemisphere at the ground, of the light a unit
// isotropic source in the air sends there (the ground's share of the transfer f_ms).
vec3 ground_transfer_mean() {
  vec3 t = vec3(0.0f);
  for (int i = 0; i < 16; ++i) {
    float mu = (float(i) + 0.5f) / 16.0f;
    LutScattering s = lut_march(atmosphere_bottom_radius_m, 0.0f, mu, 0.0f, 0.0f, -1.0f, kLutSourceTransfer);
    t += s.multiple * (2.0f * mu / 16.0f);
  }
  return t;
}
LutMultipleTexel multiple_scattering_texel(float r, float h, float mu_s) {
  const float pi = 3.14159265358979f;
  const float p_u = 1.0f / (4.0f * pi);
  vec3 e = vec3(0.0f);
  vec3 f_ms = vec3(0.0f);
  float e_sum = 0.0f, fz = 0.0f, fx = 0.0f, mzz = 0.0f, mxx = 0.0f, mxz = 0.0f;
  float sin_s = safe_sqrt((1.0f - mu_s) * (1.0f + mu_s));
  for (int i = 0; i < 16; ++i) {
    float x = 2.0f * (float(i) + 0.5f) / 16.0f - 1.0f;
    float mu = x * abs(x);
    float solid_angle = 2.0f * abs(x) * (2.0f / 16.0f) * (2.0f * pi / 6.0f);
    float sin_v = safe_sqrt((1.0f - mu) * (1.0f + mu));
    // The six azimuths share the ray (r, h, mu): one fan of marches (lut_march_fan, the same
    // values as lut_march(r, h, mu, mu_s, nu, -1, kLutSourceTransfer) each).
    float nus[6], mu_s0[6];
    LutScattering fan[6];
    for (int j = 0; j < 6; ++j) {
      nus[j] = mu * mu_s + sin_v * sin_s * cos(2.0f * pi * (float(j) + 0.5f) / 6.0f);
      mu_s0[j] = mu_s;
    }
    if (lut_fan_marches) lut_march_fan(r, h, mu, mu_s0, nus, 6, kLutSourceTransfer, lut_steps, fan);
    else for (int j = 0; j < 6; ++j) fan[j] = lut_march(r, h, mu, mu_s0[j], nus[j], -1.0f, kLutSourceTransfer);
    for (int j = 0; j < 6; ++j) {
      float phi = 2.0f * pi * (float(j) + 0.5f) / 6.0f;
      float nu = nus[j];
      LutScattering s = fan[j];
      vec3 l_first = s.rayleigh * lut_rayleigh_phase(nu) + s.mie * lut_mie_phase(nu);
      vec3 transfer = s.multiple;  // L_f: unit source, no phase
      if (lut_hits_ground(r, h, mu)) {
        float d = lut_distance_to_ground(r, h, mu);
        float r_g = atmosphere_bottom_radius_m;
        float mu_s_g = clamp_cosine((r * mu_s + d * nu) / r_g);
        vec3 t_g = exp(-s.optical_depth);
        vec3 sky = vec3(texture(atmosphere_ground_sky_irradiance, 0.5f * (mu_s_g + 1.0f)));
        l_first += t_g * (transmittance_to_sun(r_g, mu_s_g) * max(mu_s_g, 0.0f) + sky) * atmosphere_ground_albedo / pi;
        transfer += t_g * atmosphere_ground_albedo * atmosphere_ground_transfer;
      }
      vec3 lw = l_first * solid_angle;
      float w = lw.x + lw.y + lw.z;
      float wx = sin_v * cos(phi);
      e += lw;
      e_sum += w;
      fz += w * mu;
      fx += w * wx;
      mzz += w * mu * mu;
      mxx += w * wx * wx;
      mxz += w * mu * wx;
      f_ms += transfer * (solid_angle * p_u);
    }
  }
  LutMultipleTexel o;
  vec3 l2 = e * p_u;
  vec3 psi = l2 / max(vec3(1.0f) - f_ms, vec3(1e-3f));
  o.psi = psi;
  float psi_sum = psi.x + psi.y + psi.z;
  float share = psi_sum > 0.0f ? (l2.x + l2.y + l2.z) / psi_sum : 0.0f;  // s = L_2 / Psi_ms
  float k = e_sum > 0.0f ? share / e_sum : 0.0f;  // s / E: f and n from F and M
  // g = s f; m = s (3 n - I), so m_zz = s (3 n_zz - 1), m_xx = s (3 n_xx - 1), m_xz = 3 s n_xz.
  o.shape = vec4(k * fz, k * fx, 3.0f * k * mzz - (e_sum > 0.0f ? share : 0.0f),
                 3.0f * k * mxx - (e_sum > 0.0f ? share : 0.0f));
  o.m_xz = 3.0f * k * mxz;
  return o;
}
#endif

// ---- Sky-view table (x = azimuth from the sun, y = view zenith) ----
// The horizon's zenith angle at r (pi / 2 + the dip of the horizon).
float lut_horizon_zenith(float h) {
  const float pi = 3.14159265358979f;
  return 0.5f * pi + atan(safe_sqrt(lut_above(h)) / atmosphere_bottom_radius_m);
}
// Zenith: v in [0, 0.5) above the horizon, (0.5, 1] below it, sqrt-crowded towards the
// horizon; the horizon is the boundary between texel rows size.y / 2 - 1 and size.y / 2.
// Azimuth phi in [0, pi] (symmetric about the sun's vertical plane): sqrt-crowded towards
// the sun, texel 0 on the sun's plane and the last one opposite.
// Below the horizon the rows follow the logarithm of the distance to the ground instead of
// the angle: from d_h = sqrt(r^2 - rb^2) at the horizon to d = h straight down, x =
// ln(d_h / d) / ln(d_h / h). The segment's in-scatter changes with the angle like 1 / (angle
// below the horizon) near the horizon and like d where the segment is short (a viewer 2 m up:
// 5 km at the horizon, 1 km at 0.1 degrees down, 40 m at 3 degrees): in ln d both ends are
// smooth, and near the horizon x grows like the square root of the angle (the rows crowd
// there by themselves). Angle rows (sqrt-crowded) measured 6 % off at 0.1 degrees down from
// 2 m, rows linear in d 3500 % off towards the nadir. A viewer exactly on the ground keeps
// the angle rows (its rays below the horizon have no length).
bool sky_view_ground_by_distance(float h) { return h > 1e-3f; }
// The distance rows end with the nadir on the last texel's centre (v = 1 - half a texel):
// ln d is coarse in angle near the nadir, and a clamp to a centre half a texel short of it
// left the steepest rays 2-3 % off.
float sky_view_nadir_span() { return 0.5f - 0.5f / float(sky_view_size.y); }
float sky_view_v(float h, float mu) {
  const float pi = 3.14159265358979f;
  float zh = lut_horizon_zenith(h);
  float theta = acos(clamp_cosine(mu));
  if (theta < zh) return 0.5f * (1.0f - sqrt(max(zh - theta, 0.0f) / zh));
  if (sky_view_ground_by_distance(h)) {
    float r = atmosphere_bottom_radius_m + h;
    float d_h = sqrt(lut_above(h));
    float d = lut_hits_ground(r, h, mu) ? lut_distance_to_ground(r, h, mu) : d_h;
    return 0.5f + sky_view_nadir_span() * clamp(log(d_h / max(d, h)) / log(d_h / h), 0.0f, 1.0f);
  }
  return 0.5f + 0.5f * sqrt(min(max(theta - zh, 0.0f) / (pi - zh), 1.0f));
}
float sky_view_mu(float h, float v) {
  const float pi = 3.14159265358979f;
  float zh = lut_horizon_zenith(h);
  if (v < 0.5f) {
    float x = 1.0f - 2.0f * v;
    return cos(zh - x * x * zh);
  }
  if (sky_view_ground_by_distance(h)) {
    float x = min((v - 0.5f) / sky_view_nadir_span(), 1.0f);
    float r = atmosphere_bottom_radius_m + h;
    float d_h = sqrt(lut_above(h));
    float d = d_h * exp(-x * log(d_h / h));
    // rb^2 = r^2 + 2 r mu d + d^2 along the ray, with r^2 - rb^2 from h.
    return clamp_cosine(-(lut_above(h) + d * d) / (2.0f * r * d));
  }
  float x = 2.0f * v - 1.0f;
  return cos(zh + x * x * (pi - zh));
}
float sky_view_cos_phi(float mu, float mu_s, float nu) {
  float denom = safe_sqrt((1.0f - mu * mu) * (1.0f - mu_s * mu_s));
  if (denom < 1e-6f) return 1.0f;
  return clamp((nu - mu * mu_s) / denom, -1.0f, 1.0f);
}
// From space (a viewer above the atmosphere: h > its top's height) the table holds only
// the rays that cross the atmosphere without meeting the ground, all of its rows: row v at
// the tangent altitude (the ray's lowest point above the bottom sphere) H (3 v^2 - 2 v^3),
// crowded at both limbs: at the ground's, where the air is densest and the light changes
// fastest, and at the top's, where the light falls to 0 as the square root of the depth
// below the top (linear in v there; H v^2 alone left the top's last 600 m 2.6x too bright).
// The ground's pixels are the volume's or marched. The viewer's radius r is kept exactly.
bool sky_view_from_space(float h) {
  return h > atmosphere_top_radius_m - atmosphere_bottom_radius_m;
}
float sky_view_space_mu(float r, float v) {
  float big_h = atmosphere_top_radius_m - atmosphere_bottom_radius_m;
  float p = atmosphere_bottom_radius_m + big_h * v * v * (3.0f - 2.0f * v);  // the impact parameter
  float q = p / r;
  return -safe_sqrt((1.0f - q) * (1.0f + q));
}
float sky_view_space_v(float r, float mu) {
  float big_h = atmosphere_top_radius_m - atmosphere_bottom_radius_m;
  float p = r * safe_sqrt((1.0f - mu) * (1.0f + mu));
  float y = clamp((p - atmosphere_bottom_radius_m) / big_h, 0.0f, 1.0f);
  return 0.5f - sin(asin(1.0f - 2.0f * y) / 3.0f);  // the inverse of 3 v^2 - 2 v^3
}
// From space the table stores ln(L / c + kSkyViewSpaceFloor), where c is the ray's chord
// through the atmosphere, 2 sqrt(rt^2 - p^2) for impact parameter p, so that the lookup's
// bilinear blend is geometric where the radiance falls by orders of magnitude (the ring
// crossing into the planet's shadow: in linear values a dim texel beside a lit one came out
// tens of times too bright) and still right at the top's limb, where L falls to 0 with the
// chord (the logarithm of L itself blended a texel of no light with its lit neighbour there,
// earth_space's sky p99 73 %). L / c is about the air's in-scatter per metre at the tangent
// point: exponential in the tangent altitude, which a geometric blend follows exactly.
// Inside the atmosphere the table holds L as it is.
const float kSkyViewSpaceFloor = 1e-30f;
float sky_view_space_chord(float r, float mu) {
  float rt = atmosphere_top_radius_m;
  float p = r * safe_sqrt((1.0f - mu) * (1.0f + mu));
  return 2.0f * safe_sqrt((rt - p) * (rt + p));
}
vec3 sky_view_space_encode(vec3 x, float chord) {
  return log(max(x, vec3(0.0f)) / max(chord, 1.0f) + vec3(kSkyViewSpaceFloor));
}
vec3 sky_view_space_decode(vec3 y, float chord) {
  return max(exp(y) - vec3(kSkyViewSpaceFloor), vec3(0.0f)) * max(chord, 1.0f);
}
// The texel (i, j)'s value: the march along its direction (from space: from where it enters).
// Row j's view zenith cosine, and texel i's cosine with the sun in that row (of n azimuths:
// sky_view_size.x, or sky_view_multiple_size.x for the multiple table).
float sky_view_texel_mu(float r, float h, int j) {
  float v = (float(j) + 0.5f) / float(sky_view_size.y);
  return sky_view_from_space(h) ? sky_view_space_mu(r, v) : sky_view_mu(h, v);
}
// From space the azimuths follow the sun's cosine at the ray's tangent point, s = A + B cos
// phi (A = cos(gamma) mu_s, B = sin(gamma) sqrt(1 - mu_s^2), gamma the angle at the planet's
// centre from the viewer to the tangent point: cos(gamma) = p / r = sqrt(1 - mu^2)), crowded
// where s crosses the ground's shadow at the tangent altitude t, s0 = -sqrt(2 t / rb):
// x = (G(1) - G(cos phi)) / (G(1) - G(-1)) (G of s - s0, sky_view_space_g: asinh with width
// kSkyViewSpaceShadowWidth on the lit side; even, width kSkyViewSpaceShadeWidth, over the
// shadow's first kSkyViewSpaceShadeDepth, whose light comes from the ray's flanks and whose
// logarithm is about quadratic in s; coarse beyond). There the ring's light falls by orders of magnitude within a few degrees of azimuth,
// wherever the shadow cuts the ring (by the angle from the sun the texels were 3-4 degrees
// apart there; a dim pixel beside the edge came out 40-90 % off). Away from the edge the
// radiance is smooth in cos phi. A sun at the viewer's zenith or nadir (B = 0) has no
// azimuth: x = (1 - cos phi) / 2.
const float kSkyViewSpaceShadowWidth = 0.02f, kSkyViewSpaceShadeWidth = 0.03f, kSkyViewSpaceShadeDepth = 0.25f,
            kSkyViewSpaceTailWidth = 0.5f;
// asinh without the cancellation of log(x + sqrt(x^2 + 1)) for x < 0 (how llvmpipe computes
// it: at x = -45 it lost every digit), the same on the CPU.
float lut_asinh(float x) {
  float a = abs(x);
  float y = log(a + sqrt(a * a + 1.0f));
  return x < 0.0f ? -y : y;
}
float sky_view_space_g(float u) {
  if (u >= 0.0f) return lut_asinh(u / kSkyViewSpaceShadowWidth);
  if (u >= -kSkyViewSpaceShadeDepth) return u / kSkyViewSpaceShadeWidth;
  return -kSkyViewSpaceShadeDepth / kSkyViewSpaceShadeWidth + (u + kSkyViewSpaceShadeDepth) / kSkyViewSpaceTailWidth;
}
float sky_view_space_g_inverse(float g) {
  if (g >= 0.0f) return kSkyViewSpaceShadowWidth * sinh(g);
  float g_deep = -kSkyViewSpaceShadeDepth / kSkyViewSpaceShadeWidth;
  if (g >= g_deep) return g * kSkyViewSpaceShadeWidth;
  return -kSkyViewSpaceShadeDepth + (g - g_deep) * kSkyViewSpaceTailWidth;
}
struct SkyViewSpaceAzimuth {
  float a, b, s0, g_top, g_span;  // G(1), G(1) - G(-1)
};
SkyViewSpaceAzimuth sky_view_space_azimuth(float r, float mu, float mu_s) {
  SkyViewSpaceAzimuth z;
  float cos_gamma = safe_sqrt((1.0f - mu) * (1.0f + mu));  // p / r
  float t = max(r * cos_gamma - atmosphere_bottom_radius_m, 0.0f);
  z.a = cos_gamma * mu_s;
  z.b = abs(mu) * safe_sqrt((1.0f - mu_s) * (1.0f + mu_s));
  z.s0 = -sqrt(2.0f * t / atmosphere_bottom_radius_m);
  z.g_top = sky_view_space_g(z.a + z.b - z.s0);
  z.g_span = z.g_top - sky_view_space_g(z.a - z.b - z.s0);
  return z;
}
float sky_view_space_x(SkyViewSpaceAzimuth z, float cos_phi) {
  if (!(z.g_span > 1e-6f)) return 0.5f - 0.5f * cos_phi;
  float g = sky_view_space_g(z.a + z.b * cos_phi - z.s0);
  return clamp((z.g_top - g) / z.g_span, 0.0f, 1.0f);
}
float sky_view_space_cos_phi(SkyViewSpaceAzimuth z, float x) {
  if (!(z.g_span > 1e-6f)) return 1.0f - 2.0f * x;
  float s = z.s0 + sky_view_space_g_inverse(z.g_top - x * z.g_span);
  return clamp((s - z.a) / z.b, -1.0f, 1.0f);
}
float sky_view_texel_nu(float r, float h, float mu, float mu_s, int i, int n) {
  const float pi = 3.14159265358979f;
  float u = float(i) / float(max(n - 1, 1));
  float cos_phi = sky_view_from_space(h) ? sky_view_space_cos_phi(sky_view_space_azimuth(r, mu, mu_s), u) : cos(pi * u * u);
  return clamp_cosine(mu * mu_s + safe_sqrt((1.0f - mu * mu) * (1.0f - mu_s * mu_s)) * cos_phi);
}
// The march of texel (i, j) of n azimuths with the given source.
LutScattering sky_view_march(float r, float h, float mu_s, int i, int j, int n, int source) {
  bool space = sky_view_from_space(h);
  float mu = sky_view_texel_mu(r, h, j);
  float nu = sky_view_texel_nu(r, h, mu, mu_s, i, n);
  if (space) {
    AtmosphereRay e = viewer_at_boundary(r, mu, mu_s, nu, -1.0f);
    if (e.misses) return lut_zero();
    return lut_march(e.r, atmosphere_top_radius_m - atmosphere_bottom_radius_m, e.mu, e.mu_s, nu, -1.0f, source);
  }
  return lut_march(r, h, mu, mu_s, nu, -1.0f, source);
}
// What a texel of row j stores (sky_view_space_encode from space, else the values).
LutScattering sky_view_stored(LutScattering s, float r, float h, int j) {
  if (!sky_view_from_space(h)) return s;
  float chord = sky_view_space_chord(r, sky_view_texel_mu(r, h, j));
  s.rayleigh = sky_view_space_encode(s.rayleigh, chord);
  s.mie = sky_view_space_encode(s.mie, chord);
  s.multiple = sky_view_space_encode(s.multiple, chord);
  return s;
}
// The single-scattering tables' texel (sky_view_rayleigh, sky_view_mie), and the multiple
// table's (sky_view_multiple: its own azimuths, the same rows). The multiple part changes
// slowly with the azimuth (the second order's shape is a sum of low Legendre terms): at half
// of the single tables' azimuths it was as it was, at a quarter (the default, 24 of 96) it
// moves by a tenth of a point of median or less, for a quarter of the multiple part's
// lookups (BENCHMARKS.md, "The sky view's multiple table at its own azimuths").
LutScattering sky_view_texel(float r, float h, float mu_s, int i, int j) {
  return sky_view_stored(sky_view_march(r, h, mu_s, i, j, sky_view_size.x, kLutSourceSunSingle), r, h, j);
}
LutScattering sky_view_multiple_texel(float r, float h, float mu_s, int i, int j) {
  return sky_view_stored(sky_view_march(r, h, mu_s, i, j, sky_view_multiple_size.x, kLutSourceSunMultiple), r, h, j);
}
#ifdef ORRERY_CPU
// ---- CPU only: a sky-view row at once ----
// Row j of the sky view for a viewer at r (altitude h, sun cosine mu_s) into single[0 ..
// sky_view_size.x) and, where multiple is not null, multiple[0 .. sky_view_multiple_size.x):
// the same values as sky_view_texel and sky_view_multiple_texel. Their rays share their
// geometry and differ in the sun: the view nodes once (lut_fan_nodes), then each table's
// azimuths (lut_fan_directions).
void sky_view_row(float r, float h, float mu_s, int j, LutScattering* single, LutScattering* multiple) {
  bool space = sky_view_from_space(h);
  float mu = sky_view_texel_mu(r, h, j);
  // The march's ray: from the viewer, or from where it enters the atmosphere (its r, mu
  // and altitude do not depend on the azimuth; its sun cosine does).
  float r0 = r, h0 = h, mu0 = mu;
  if (space) {
    AtmosphereRay e = viewer_at_boundary(r, mu, mu_s, mu_s, -1.0f);
    if (e.misses) {
      for (int i = 0; i < sky_view_size.x; ++i) single[i] = lut_zero();
      if (multiple)
        for (int i = 0; i < sky_view_multiple_size.x; ++i) multiple[i] = lut_zero();
      return;
    }
    r0 = e.r;
    mu0 = e.mu;
    h0 = atmosphere_top_radius_m - atmosphere_bottom_radius_m;
  }
  LutFan fan = lut_fan_nodes(r0, h0, mu0, lut_steps);
  for (int part = 0; part < 2; ++part) {
    LutScattering* out = part == 0 ? single : multiple;
    if (!out) continue;
    const int n_az = part == 0 ? sky_view_size.x : sky_view_multiple_size.x;
    std::vector<float> nus(static_cast<std::size_t>(n_az)), mu_s0(static_cast<std::size_t>(n_az));
    for (int i = 0; i < n_az; ++i) {
      float nu = sky_view_texel_nu(r, h, mu, mu_s, i, n_az);
      nus[static_cast<std::size_t>(i)] = nu;
      // The texel's own sun cosine at the march's start (from space: where its ray enters).
      mu_s0[static_cast<std::size_t>(i)] = space ? viewer_at_boundary(r, mu, mu_s, nu, -1.0f).mu_s : mu_s;
    }
    lut_fan_directions(fan, mu_s0.data(), nus.data(), n_az, part == 0 ? kLutSourceSunSingle : kLutSourceSunMultiple,
                       out);
    for (int i = 0; i < n_az; ++i) out[i] = sky_view_stored(out[i], r, h, j);
  }
}
#endif

// A pixel's lookup: both coordinates, the zenith clamped to the texel centres of its own
// side of the horizon so the filter never mixes sky into ground.
vec2 sky_view_uv(float r, float h, float mu, float mu_s, float nu) {
  const float pi = 3.14159265358979f;
  float cos_phi = sky_view_cos_phi(mu, mu_s, nu);
  float half_texel = 0.5f / float(sky_view_size.y);
#if !defined(LUT_VIEWER_INSIDE) || defined(ORRERY_CPU)
  // (A shader variant for a viewer inside the atmosphere compiles this out: llvmpipe ran it
  // for every sky pixel, 6 % of the Alps' sky.)
  if (sky_view_from_space(h))
    return vec2(texel_coord(sky_view_space_x(sky_view_space_azimuth(r, mu, mu_s), cos_phi), sky_view_size.x),
                clamp(sky_view_space_v(r, mu), half_texel, 1.0f - half_texel));
#endif
  float u = texel_coord(sqrt(acos(cos_phi) / pi), sky_view_size.x);
  float v = sky_view_v(h, mu);
  if (lut_hits_ground(r, h, mu)) v = clamp(v, 0.5f + half_texel, 1.0f - half_texel);
  else v = clamp(v, half_texel, 0.5f - half_texel);
  return vec2(u, v);
}
// Phase-applied radiance of the sky (or of the air in front of the ground) along a view
// ray from the table's viewer: Rayleigh and Mie with their phase functions, plus the
// multiple scattering.
// The multiple table's coordinates from the single tables' (the same row; its own azimuths).
vec2 sky_view_multiple_uv(vec2 uv) {
  float n = float(sky_view_size.x);
  float x = (uv.x - 0.5f / n) / (1.0f - 1.0f / n);  // texel_coord's inverse: sqrt(phi / pi)
  return vec2(texel_coord(x, sky_view_multiple_size.x), uv.y);
}
// A fetched texel's value for a viewer at altitude h (sky_view_space_decode from space, with
// the ray's chord: sky_view_space_chord, computed once per ray for its three tables).
vec3 sky_view_value(vec3 stored, float h, float chord) {
  return sky_view_from_space(h) ? sky_view_space_decode(stored, chord) : stored;
}
AtmosphereScattering sky_view_lookup(float r, float h, float mu, float mu_s, float nu) {
  vec2 uv = sky_view_uv(r, h, mu, mu_s, nu);
  float chord = sky_view_space_chord(r, mu);
  AtmosphereScattering s;
  s.rayleigh = sky_view_value(vec3(textureLod(sky_view_rayleigh, uv, 0.0f)), h, chord) * lut_rayleigh_phase(nu);
  s.mie = sky_view_value(vec3(textureLod(sky_view_mie, uv, 0.0f)), h, chord) * lut_mie_phase(nu);
  return s;
}
vec3 sky_view_multiple_lookup(float r, float h, float mu, float mu_s, float nu) {
  vec2 uv = sky_view_multiple_uv(sky_view_uv(r, h, mu, mu_s, nu));
  return sky_view_value(vec3(textureLod(sky_view_multiple, uv, 0.0f)), h, sky_view_space_chord(r, mu));
}

// ---- Aerial perspective: depth slices ----
// Slice k of N (k = 0 .. N - 1) ends at aerial_slice_distance(k), from the viewer (from
// space: from where the column's ray enters), f = (k + 1) / N:
//  - inside the atmosphere at D f^2 for every column, crowded towards the viewer (D reaches
//    the farthest visible terrain); the columns go on under the ground
//    (lut_march_through_ground), so a pixel reads its neighbours at its own distance;
//  - from space a column spans its own path, crowded towards the ground, end (1 - (1 - f)^2)
//    (to the ground, or out of the atmosphere again).
float aerial_slice_distance(int k, int n, float depth, float end, bool outside) {
  float f = float(k + 1) / float(n);
#if !defined(LUT_VIEWER_INSIDE) || defined(ORRERY_CPU)  // (never outside: compiled out, with what feeds end)
  if (outside) return end * (1.0f - (1.0f - f) * (1.0f - f));
#endif
  return depth * f * f;
}
// The slice coordinate x of distance d (slice k is at x = k; x < 0 before the first).
float aerial_slice_coordinate(float d, int n, float depth, float end, bool outside) {
#if !defined(LUT_VIEWER_INSIDE) || defined(ORRERY_CPU)
  if (outside) return (1.0f - sqrt(max(1.0f - min(d / max(end, 1.0f), 1.0f), 0.0f))) * float(n) - 1.0f;
#endif
  return sqrt(min(d / max(depth, 1.0f), 1.0f)) * float(n) - 1.0f;
}

// ---- Aerial perspective from space: columns by azimuth and impact parameter ----
// For a viewer above the atmosphere's top the volume's columns are not the screen's: column
// (i, j) of n_i x n_j is the ray from the viewer at azimuth phi = pi i / (n_i - 1) about the
// viewer's vertical, from the sun's side ([0, pi]: the atmosphere is symmetric about the
// sun's vertical plane, as for the sky view), and at impact parameter p (the ray's closest
// approach to the planet's centre):
//  - rows j < n_j / 2 meet the ground, p = rb y (2 - y), y = j / (n_j / 2 - 1) from the
//    centre ray (0) to the ground's limb (rb): a ray's path to the ground changes like
//    sqrt(rb - p) there, which is linear in y;
//  - rows j >= n_j / 2 cross the atmosphere beside the planet, p = rb + H (3 y^2 - 2 y^3)
//    from the ground's limb to the top's (crowded at both, as the sky view's space rows).
// The ground's limb lies between the two halves and a lookup keeps to its own half, so no
// pixel blends columns that meet the ground with columns that miss it. (Screen-space columns
// straddled the limb all round the disc, and their pixels had to march: 8.5 of earth_space's
// 14 ms of marches on llvmpipe.) The columns depend only on the viewer's radius and the
// sun's cosine: turning the camera leaves the volume as it is.
float aerial_space_p(int j, int n) {
  int half_n = n / 2;
  float rb = atmosphere_bottom_radius_m;
  if (j < half_n) {
    float y = float(j) / float(max(half_n - 1, 1));
    return rb * y * (2.0f - y);
  }
  float y = float(j - half_n) / float(max(n - half_n - 1, 1));
  return rb + (atmosphere_top_radius_m - rb) * y * y * (3.0f - 2.0f * y);
}
// From space the columns' in-scatter is stored as its logarithm (offset by
// kLutAerialSpaceFloor), so that the lookup's bilinear blend of neighbouring columns is
// geometric: past the terminator the in-scatter falls by orders of magnitude within a few
// columns (the shadow rising through the air above the ground), and a linear blend of a lit
// column and a dark one left the night side next to it 10-300x too bright. (The same for the
// sky view from space made Valles Marineris' sky 0.09 -> 0.13 % median, and did not make a
// sky-view table usable far out: earth_space's sky p99 0.9 -> 73 %.)
const float kLutAerialSpaceFloor = 1e-8f;
vec3 aerial_space_encode(vec3 x) { return log(max(x, vec3(0.0f)) + vec3(kLutAerialSpaceFloor)); }
vec3 aerial_space_decode(vec3 y) { return max(exp(y) - vec3(kLutAerialSpaceFloor), vec3(0.0f)); }
// Column (i, j)'s ray from a viewer at radius r (sun cosine mu_s): x = its zenith cosine at
// the viewer, y = its cosine with the sun.
vec2 aerial_space_column(int i, int j, ivec2 n, float r, float mu_s) {
  const float pi = 3.14159265358979f;
  float phi = pi * float(i) / float(max(n.x - 1, 1));
  float q = aerial_space_p(j, n.y) / r;
  float mu = -safe_sqrt((1.0f - q) * (1.0f + q));
  float nu = clamp_cosine(mu * mu_s + safe_sqrt((1.0f - mu * mu) * (1.0f - mu_s * mu_s)) * cos(phi));
  return vec2(mu, nu);
}
// The lookup position of a ray with impact parameter p and azimuth phi (from the sun's side)
// that meets the ground or not (ground): the columns' texture coordinates, the row within
// the centres of its own half.
vec2 aerial_space_uv(float p, float phi, bool ground, ivec2 n) {
  const float pi = 3.14159265358979f;
  int half_n = n.y / 2;
  float rb = atmosphere_bottom_radius_m;
  float row;
  if (ground) {
    float y = 1.0f - safe_sqrt(1.0f - min(p / rb, 1.0f));
    row = y * float(max(half_n - 1, 1));
  } else {
    float x = clamp((p - rb) / (atmosphere_top_radius_m - rb), 0.0f, 1.0f);
    float y = 0.5f - sin(asin(1.0f - 2.0f * x) / 3.0f);  // the inverse of 3 y^2 - 2 y^3
    row = float(half_n) + y * float(max(n.y - half_n - 1, 1));
  }
  return vec2(texel_coord(clamp(phi / pi, 0.0f, 1.0f), n.x), (row + 0.5f) / float(n.y));
}

// ---- Aerial perspective: a slice, then the segment's own ray ----
// The segment to distance d along the ray (r, altitude h, mu; sun mu_s, nu) from slice a at
// d_a <= d (the march from the viewer to d_a, blended across the froxels around the pixel):
// the piece [d_a, d] of the pixel's own ray is added as one interval of lut_integrate's
// (densities and view transmittance exponential between its ends, the sun's transmittance
// and Psi_ms weighted by the integrand's centroid). The slices crowd towards the viewer,
// so the piece is short where the air changes fastest. Interpolating between two slices
// instead, in proportion to 1 - transmittance, assumed uniform air and sun between them: a
// steep ray crosses a scale height within a slice, and a low sun's transmittance changes
// as steeply (a 5 m segment from 2 km came out 2.5 % dark, terrain under a low sun up to
// 11 %). One interval, not lut_integrate's loop: on llvmpipe each node of the general march
// cost the Alps frame about 3 ms, and a second Psi_ms lookup 1.5 ms.
// sun_end: the sun's transmittance at the piece's end (the surface point's, which its
// lighting has computed already: transmittance_to_sun there).
LutScattering aerial_perspective_beyond(LutScattering a, float r, float h, float mu, float mu_s, float nu,
                                        float d_a, float d, vec3 sun_end) {
  float len = d - d_a;
  if (len <= 0.0f) return a;
  float alt0 = max(lut_altitude_at(r, h, mu, d_a), 0.0f);
  float alt1 = max(lut_altitude_at(r, h, mu, d), 0.0f);
  float r0 = clamp_radius(atmosphere_bottom_radius_m + alt0);
  float r1 = clamp_radius(atmosphere_bottom_radius_m + alt1);
  float mu_s0 = clamp_cosine((r * mu_s + d_a * nu) / r0);
  float mu_s1 = clamp_cosine((r * mu_s + d * nu) / r1);
  vec3 dens0 = lut_density(alt0);
  vec3 dens1 = lut_density(alt1);
  float kr = -(alt1 - alt0) / atmosphere_rayleigh_scale_height_m;
  float km = -(alt1 - alt0) / atmosphere_mie_scale_height_m;
  vec2 ray_i = lut_exp_interval(dens0.x, dens1.x, kr, len);
  vec2 mie_i = lut_exp_interval(dens0.y, dens1.y, km, len);
  vec3 dtau = atmosphere_rayleigh_scattering * ray_i.x + atmosphere_mie_extinction * mie_i.x +
              atmosphere_absorption_extinction * (0.5f * len * (dens0.z + dens1.z));
  vec3 t0 = exp(-a.optical_depth);
  vec3 t1 = t0 * exp(-dtau);
  vec3 sun0 = transmittance_to_sun(r0, mu_s0);
  vec3 sun1 = sun_end;
  // Psi_ms changes slowly: one lookup, at the end.
  LutMultiple ms_end = multiple_scattering_toward(r1, mu_s1, clamp_cosine((r * mu + d) / r1), nu);
  vec2 q0 = lut_exp_interval(t0.x * dens0.x, t1.x * dens1.x, kr - dtau.x, len);
  vec2 q1 = lut_exp_interval(t0.y * dens0.x, t1.y * dens1.x, kr - dtau.y, len);
  vec2 q2 = lut_exp_interval(t0.z * dens0.x, t1.z * dens1.x, kr - dtau.z, len);
  vec2 m0 = lut_exp_interval(t0.x * dens0.y, t1.x * dens1.y, km - dtau.x, len);
  vec2 m1 = lut_exp_interval(t0.y * dens0.y, t1.y * dens1.y, km - dtau.y, len);
  vec2 m2 = lut_exp_interval(t0.z * dens0.y, t1.z * dens1.y, km - dtau.z, len);
  vec3 ray_w = atmosphere_rayleigh_scattering * vec3(q0.x, q1.x, q2.x);
  vec3 mie_w = atmosphere_mie_scattering * vec3(m0.x, m1.x, m2.x);
  vec3 ray_c = vec3(q0.y, q1.y, q2.y);
  vec3 mie_c = vec3(m0.y, m1.y, m2.y);
  LutScattering s = a;
  s.rayleigh += ray_w * mix(sun0, sun1, ray_c);
  s.mie += mie_w * mix(sun0, sun1, mie_c);
  s.multiple += ray_w * ms_end.rayleigh + mie_w * ms_end.mie;
  s.optical_depth = a.optical_depth + dtau;
  return s;
}
