/*
 * tire.h -- tire force models shared by every shipped plugin.
 *
 * Three models, one interface:
 *   linear     Fy = -C alpha, Fx = Cx kappa (closed-form reference; no limit)
 *   pacejka89  Bakker-Nyborg-Pacejka 1987 Magic Formula with load-dependent
 *              coefficients, the public passenger-car set
 *              (../shared/data/models.md §1.1)
 *   mf         Magic Formula MF 5.2 (PAC2002) or MF 6.1 read from a .tir
 *              property file (models.md §1.2, §1.3), pure and combined slip
 *
 * Axes and signs: ISO 8855 wheel axes (x forward along the wheel heading,
 * y left, z up).  alpha = atan(vy_contact / |vx_contact|): a tire sliding
 * to the left has alpha > 0 and pushes right, Fy < 0.  kappa = (omega*Re -
 * vx)/|vx|, > 0 when driving.  gamma is the inclination angle, rad, positive
 * with the top of the wheel leaning to the left (ISO).  Forces in N.
 *
 * MF files describe a tire on one side (TYRESIDE).  A tire mounted on the
 * other side is the mirror image: Fy(alpha, gamma) = -Fy_file(-alpha,
 * -gamma), Fx unchanged, so a car with one file on both sides is left/right
 * symmetric even though real files carry ply-steer and conicity offsets.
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
    int fittyp;           /* 6/21 = MF 5.2, 61 = MF 6.1              */
    int side;             /* enum tire_side of the file (TYRESIDE)   */
    int has_combined_y;   /* file has RBY1 (else combined Fy falls back) */
    int has_combined_x;   /* file has RBX1                           */
    double fnomin, unloaded_radius, vertical_stiffness, vertical_damping;
    double nompres, inflpres;
    /* scaling */
    double lfzo, lcx, lmux, lex, lkx, lhx, lvx, lcy, lmuy, ley, lky, lhy, lvy;
    double lxal, lyka, lvyka, lkyc, lgay;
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

/* What a vehicle file sets per axle ([tire.front] / [tire.rear]). */
struct tire_params {
    int model;                    /* enum tire_model                        */
    double cornering_stiffness;   /* linear: N/rad per tire (> 0)           */
    double longitudinal_stiffness;/* linear: N per unit slip per tire       */
    double vertical_stiffness;    /* N/m; overrides the file's value        */
    double vertical_damping;      /* N.s/m                                  */
    double rolling_resistance;    /* coefficient f_rr (Fx = -f_rr Fz)       */
    double mu_scale;              /* multiplies the friction (LMUX, LMUY)   */
    double pressure;              /* Pa, MF 6.1 only; 0 = file's INFLPRES   */
    char file[1024];              /* .tir path, or "builtin:NAME.tir"       */
    /* filled by tire_setup(): */
    struct tire_mf mf;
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

/* Pure lateral force (kappa = 0), N.  fz in N (<= 0 gives 0). */
double tire_fy_pure(const struct tire_params *t, int side, double fz,
                    double alpha, double gamma);

/* Combined slip: longitudinal and lateral force, N.  Where the file has no
 * combined-slip coefficients the documented fallback is a friction ellipse
 * on the pure-slip forces. */
void tire_forces(const struct tire_params *t, int side, double fz,
                 double kappa, double alpha, double gamma, double *fx,
                 double *fy);

/* Cornering stiffness -dFy/dalpha at alpha = 0, kappa = 0, gamma = 0
 * (the MF's Kya, without offsets), N/rad, > 0. */
double tire_cornering_stiffness(const struct tire_params *t, double fz);

/* Peak lateral friction coefficient muy at load fz (linear: +inf). */
double tire_mu_y(const struct tire_params *t, double fz);

#endif
