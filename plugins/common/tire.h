/*
 * tire.h -- tire force models shared by every shipped plugin.
 *
 * Three models, one interface:
 *   linear     Fy = -C alpha, Fx = Cx kappa (closed-form reference; no limit)
 *   pacejka89  Bakker-Nyborg-Pacejka 1987 Magic Formula with load-dependent
 *              coefficients, the public passenger-car set
 *              (docs/models.md §1.1)
 *   mf         Magic Formula MF 5.2 (PAC2002) or MF 6.1 read from a .tir
 *              property file (docs/models.md §1.2, §1.3), pure and combined slip
 *
 * Axes and signs: ISO 8855 wheel axes (x forward along the wheel heading,
 * y left, z up).  alpha = atan(vy_contact / |vx_contact|): a tire sliding
 * to the left has alpha > 0 and pushes right, Fy < 0.  kappa = (omega*Re -
 * vx)/|vx|, > 0 when driving.  gamma is the inclination angle, rad, positive
 * with the top of the wheel leaning to the left (ISO).  Forces in N.
 *
 * MF files describe a tire on one side (TYRESIDE).  A tire mounted on the
 * other side is the mirror image: Fy(alpha, gamma) = -Fy_file(-alpha,
 * -gamma), Fx(kappa, alpha, gamma) = Fx_file(kappa, -alpha, -gamma), so a
 * car with one file on both sides is left/right symmetric even though real
 * files carry ply-steer and conicity offsets.  The `side` argument below is
 * where the tire is mounted; linear and pacejka89 are symmetric already.
 *
 * Slip inputs.  The MF models take alpha* = tan(alpha) as their slip
 * (MF "useMode 2x", as MFeval), gamma* = sin(gamma); the linear model uses
 * alpha itself (Fy = -C alpha, so its slope at 0 is C exactly); pacejka89
 * uses alpha in degrees and kappa in percent, as Bakker et al. (1987).
 *
 * Combined slip.  MF files with RBY1 (RBX1) use the MF's own weighting
 * functions Gyk, SVyk (Gxa).  Where a file lacks them, and for pacejka89,
 * the pure-slip forces are scaled by one smooth factor
 *     g = 1 / sqrt(1 + (Fx0/Dx)^2 (Fy0/Dy)^2),   Dx = mux Fz, Dy = muy Fz,
 * so Fx = g Fx0, Fy = g Fy0: unchanged where either pure force is zero,
 * never larger than the pure force, and (Fx/Dx)^2 + (Fy/Dy)^2 <= max(1,
 * (Fx0/Dx)^2, (Fy0/Dy)^2) (= 1 once either pure force saturates): a friction
 * ellipse without the kink of a clipped one.  It weighs forces, offsets
 * included: at kappa = 0 a file's SHx still gives some Fx0, so Fy there is
 * a hair (~1e-4 for the Sedan file) below tire_fy_pure().  The MF's own
 * functions instead give exactly the pure force at kappa = 0 (alpha = 0).
 * The linear model has no coupling.
 *
 * Smoothness.  Forces are smooth in (fz > 0, kappa, alpha, gamma) except
 * where the MF standard switches the curvature on sgn(alpha_y) (PEY3/PEY4)
 * and sgn(kappa_x) (PEX4): there the force and its first two derivatives
 * are continuous (the E term is O(x^3)), only the third jumps.  MF caps
 * E <= 1 as the standard does.  Fz <= 0 gives zero force in every model.
 *
 * Friction scaling.  mu_scale multiplies LMUX and LMUY (MF) or D
 * (pacejka89; B follows, so the cornering stiffness does not change).  The
 * MF's offsets use lambda'_mu = lambda*_mu (A_mu = 1, as MFeval/TNO), so
 * they scale with mu_scale too.
 *
 * Not here.  No rolling resistance (the vehicle models apply
 * rolling_resistance * Fz at the wheel spin), no turn slip, no speed
 * dependence (LMUV), no relaxation length, no moments.
 *
 * All functions are pure and reentrant; a struct tire_params is read-only
 * after tire_setup().
 */
#ifndef MMD_TIRE_H
#define MMD_TIRE_H

#include <stddef.h>

enum tire_model { TIRE_LINEAR = 0, TIRE_PACEJKA89 = 1, TIRE_MF = 2 };
enum tire_side { TIRE_LEFT = +1, TIRE_RIGHT = -1 };

/* Magic Formula coefficients as read from a .tir file.  Keys a file lacks
 * are 0, scaling factors 1 (as MFeval). */
struct tire_mf {
    int fittyp;           /* 6/21 = MF 5.2, 61/62 = MF 6.1 equations */
    int side;             /* enum tire_side of the file (TYRESIDE)   */
    int has_combined_y;   /* file has RBY1 (else combined Fy falls back) */
    int has_combined_x;   /* file has RBX1                           */
    int shipped;          /* a file mmd ships (builtin:, or the same
                             bytes as one): its gaps are documented   */
    double fnomin, unloaded_radius, vertical_stiffness, vertical_damping;
    double nompres, inflpres;
    /* scaling */
    double lfzo, lcx, lmux, lex, lkx, lhx, lvx, lcy, lmuy, ley, lky, lhy, lvy;
    double lxal, lyka, lvyka, lkyc, lgay, lgax;
    /* longitudinal */
    double pcx1, pdx1, pdx2, pdx3, pex1, pex2, pex3, pex4, pkx1, pkx2, pkx3;
    double phx1, phx2, pvx1, pvx2, ppx1, ppx2, ppx3, ppx4;
    double rbx1, rbx2, rbx3, rcx1, rex1, rex2, rhx1;
    /* lateral */
    double pcy1, pdy1, pdy2, pdy3, pey1, pey2, pey3, pey4, pey5;
    double pky1, pky2, pky3, pky4, pky5, pky6, pky7;
    double phy1, phy2, phy3, pvy1, pvy2, pvy3, pvy4;
    double ppy1, ppy2, ppy3, ppy4, ppy5;
    double rby1, rby2, rby3, rby4, rcy1, rey1, rey2, rhy1, rhy2;
    double rvy1, rvy2, rvy3, rvy4, rvy5, rvy6;
    /* rolling resistance */
    double qsy1;
};

/* Per-file constants of the MF equations, derived by tire_setup() from mf,
 * mu_scale and pressure so the hot path does no repeated work.  Private to
 * the tire module (tire_mf.c); field names follow the .tir keys, scaling
 * factors folded in. */
struct tire_mf_coef {
    int v61;              /* MF 6.1 equations (else MF 5.2)          */
    int pky4_is_2;        /* sin(2 atan q) = 2q/(1+q^2) applies      */
    int comb_x, comb_y;   /* the file's combined-slip functions apply */
    double fz0, inv_fz0;  /* Fz0' = FNOMIN LFZO and 1/Fz0'           */
    double gam_y, gam_x;  /* camber scale: 5.2 LGAY / LGAX, 6.1 1    */
    /* lateral, pure */
    double cy, muy1, muy2, pdy3, ey1, ey2, pey3, pey4, pey5;
    double kya_c, kya_q, pky2, pky3, pky4, pky5, kyg6, kyg7;
    double shy1, shy2, phy3, svy1, svy2, svy3, svy4;
    /* lateral, combined */
    double rby1, rby2, rby3, rby4, rcy1, rey1, rey2, rhy1, rhy2;
    double rvy1, rvy2, rvy3, rvy4, rvy5, rvy6;
    /* longitudinal, pure */
    double cx, mux1, mux2, pdx3, ex1, ex2, ex3, pex4, kx1, kx2, pkx3;
    double shx1, shx2, svx1, svx2;
    /* longitudinal, combined */
    double rbx1, rbx2, rbx3, rcx1, rex1, rex2, rhx1;
};

/* What a vehicle file sets per axle ([tire.front] / [tire.rear]). */
struct tire_params {
    int model;                    /* enum tire_model                        */
    double cornering_stiffness;   /* linear: N/rad per tire (> 0)           */
    double longitudinal_stiffness;/* linear: N per unit slip per tire       */
    double vertical_stiffness;    /* N/m; overrides the file's value        */
    double vertical_damping;      /* N.s/m                                  */
    double rolling_resistance;    /* f_rr: the vehicle models apply f_rr Fz
                                     at the wheel spin; not in tire_forces */
    double mu_scale;              /* multiplies the friction (LMUX, LMUY)   */
    double pressure;              /* Pa, MF 6.1 only; 0 = file's INFLPRES   */
    char file[1024];              /* .tir path, or "builtin:NAME.tir"       */
    /* mf: multipliers of the file's scaling factors (1 = as the file);
     * tire_setup() folds them into mf (LMUX and LMUY times mu_scale too). */
    struct tire_scale {
        double lky, lmuy, lcy, ley, lhy, lvy, lkx, lmux, lcx;
    } scale;
    int pure_slip_only;           /* set by a model that never calls
                                     tire_forces(): no combined-slip warning */
    /* filled by tire_setup(): */
    struct tire_mf mf;
    struct tire_mf_coef coef;
};

/* Load the file (model mf) and check the parameters.  Returns 0, or -1
 * with a message naming the file (and line, for a parse error).  Warns
 * through `warn` (may be NULL) e.g. when a file has no combined-slip
 * coefficients. */
int tire_setup(struct tire_params *t, char *err, size_t errlen,
               void (*warn)(void *ctx, const char *msg), void *warn_ctx);

/* Parse a .tir file, or an embedded one named "builtin:NAME.tir", into mf.
 * Returns 0, or -1 with "path:line: reason" in err. */
int tire_mf_load(struct tire_mf *mf, const char *path, char *err,
                 size_t errlen);

/* The same from text[0..len) in memory; name is used in messages.  Keys
 * are read per section (MASS, say, means two things); keys mmd does not
 * use are ignored; a key given twice in one section is an error.  FITTYP
 * 6/21 reads as MF 5.2 and 61/62 as MF 6.1; without FITTYP,
 * PROPERTY_FILE_FORMAT 'PAC2002' means MF 5.2 (fittyp = 6).  A file
 * without TYRESIDE is a left tire. */
int tire_mf_parse(struct tire_mf *mf, const char *text, size_t len,
                  const char *name, char *err, size_t errlen);

/* Pure lateral force (kappa = 0), N.  fz in N (<= 0 gives 0). */
double tire_fy_pure(const struct tire_params *t, int side, double fz,
                    double alpha, double gamma);

/* One slip at many loads, as a vehicle model's load-transfer loop asks:
 * tire_slip_prepare() does the part that depends on the slip alone (the
 * mirror, the MF's sin gamma) once, and tire_fy_slip() then equals
 * tire_fy_pure() at that slip for any fz. */
struct tire_slip {
    double sign;  /* -1 when an MF tire is mounted opposite its file's side */
    double alpha; /* the model's slip measure: alpha* (MF) or alpha, rad   */
    double gamma; /* the model's camber measure: gamma* (MF) or gamma, rad */
};

/* tan_alpha = tan(alpha), the MF's slip: the caller often has it in closed
 * form (a slip angle is an atan), which saves the tan. */
void tire_slip_prepare(const struct tire_params *t, int side, double alpha,
                       double tan_alpha, double gamma, struct tire_slip *s);

/* Pure lateral force at the prepared slip, N, and if slope is not NULL the
 * load sensitivity dFy/dFz into it, from the formula's own derivative (the
 * chain rule reuses the force's atan and sin: much cheaper than a second
 * evaluation).  fz <= 0 gives 0 and slope 0; the linear model's slope is 0. */
double tire_fy_slip(const struct tire_params *t, const struct tire_slip *s,
                    double fz, double *slope);

/* Combined slip: longitudinal and lateral force, N.  Where the file has no
 * combined-slip coefficients the documented fallback is a friction ellipse
 * on the pure-slip forces. */
void tire_forces(const struct tire_params *t, int side, double fz,
                 double kappa, double alpha, double gamma, double *fx,
                 double *fy);

/* Cornering stiffness -dFy/dalpha at alpha = 0, kappa = 0, gamma = 0
 * (the MF's Kya, without offsets), N/rad, > 0 (0 for fz <= 0). */
double tire_cornering_stiffness(const struct tire_params *t, double fz);

/* The same at inclination gamma, rad (MF: |Kya(gamma)|; pacejka89: B
 * scaled by 1 - a12|gamma|; linear: C).  Even in gamma, so the same on
 * either side. */
double tire_cornering_stiffness_camber(const struct tire_params *t,
                                       double fz, double gamma);

/* Peak lateral friction coefficient muy at load fz, gamma = 0, mu_scale
 * and pressure included (linear: +inf).  The formula's value for any fz. */
double tire_mu_y(const struct tire_params *t, double fz);

#endif
