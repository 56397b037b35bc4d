/*
 * test_tire.c -- the tire module (plugins/common/tire*.c, tir.c).
 *
 * MF values are third-party: MFeval.jl outputs for the shipped files
 * (docs/models.md §1.3).  pacejka89 is checked against the
 * figures of docs/models.md §1.1 and against properties of its
 * formula (slope at 0 = BCD, peak = D).  Nothing here compares against
 * numbers this module printed.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plugin-api.h"
#include "tire.h"

#define SEDAN "vehicles/tires/Sedan_Pac02Tire.tir"
#define MF185 "vehicles/tires/mf_185_80R14.tir"
#define MF61 "vehicles/tires/MagicFormula61_Parameters.tir"

/* ---- helpers ------------------------------------------------------- */

struct warnings {
    int n;
    char last[1500];
};

static void collect(void *ctx, const char *msg)
{
    struct warnings *w = ctx;
    w->n++;
    snprintf(w->last, sizeof w->last, "%s", msg);
}

/* A user's copy of a shipped file (one byte more: a last blank line), so
 * it is no shipped file; its path into buf. */
static const char *user_copy(const char *path, char *buf, size_t n)
{
    char cmd[2400];

    snprintf(buf, n, "/tmp/mmd-test-tire-%ld.tir", (long)getpid());
    snprintf(cmd, sizeof cmd, "cp '%s' '%s' && echo >> '%s'", path, buf, buf);
    cr_assert_eq(system(cmd), 0, "%s", cmd);
    return buf;
}

static void base_params(struct tire_params *t, int model)
{
    memset(t, 0, sizeof *t);
    t->model = model;
    t->cornering_stiffness = 80000.0;
    t->longitudinal_stiffness = 100000.0;
    t->vertical_stiffness = 220000.0;
    t->vertical_damping = 0.0;
    t->rolling_resistance = 0.01;
    t->mu_scale = 1.0;
    t->scale = (struct tire_scale){1, 1, 1, 1, 1, 1, 1, 1, 1};
}

static void setup_mf(struct tire_params *t, const char *file,
                     double pressure, struct warnings *w)
{
    char err[1400];
    struct warnings dummy = { 0 };

    base_params(t, TIRE_MF);
    t->pressure = pressure;
    snprintf(t->file, sizeof t->file, "%s", file);
    cr_assert_eq(tire_setup(t, err, sizeof err, collect, w ? w : &dummy), 0,
                 "setup %s: %s", file, err);
}

/* Both ways to name a shipped file. */
static const char *as_builtin(const char *path, char *buf, size_t n)
{
    snprintf(buf, n, "builtin:%s", strrchr(path, '/') + 1);
    return buf;
}

static void expect_rel(double got, double want, double rel, const char *what)
{
    double scale = fabs(want) > 1.0 ? fabs(want) : 1.0;
    cr_expect(fabs(got - want) <= rel * scale,
              "%s: got %.17g, want %.17g (rel err %.3g)", what, got, want,
              fabs(got - want) / scale);
}

static double fx_at(const struct tire_params *t, double fz, double kappa,
                    double alpha)
{
    double fx, fy;
    tire_forces(t, t->mf.side, fz, kappa, alpha, 0.0, &fx, &fy);
    return fx;
}

/* Maximum of f on [a, b] where f is unimodal (golden section). */
static double maximise(double (*f)(const void *, double), const void *ctx,
                       double a, double b, double *xmax)
{
    const double r = 0.6180339887498949;
    double x1 = b - r * (b - a), x2 = a + r * (b - a);
    double f1 = f(ctx, x1), f2 = f(ctx, x2);

    while (b - a > 1e-12) {
        if (f1 < f2) {
            a = x1; x1 = x2; f1 = f2;
            x2 = a + r * (b - a); f2 = f(ctx, x2);
        } else {
            b = x2; x2 = x1; f2 = f1;
            x1 = b - r * (b - a); f1 = f(ctx, x1);
        }
    }
    *xmax = 0.5 * (a + b);
    return f1 > f2 ? f1 : f2;
}

/* ---- MFeval.jl outputs (docs/models.md §1.3) ----------------------- */

struct sedan_row { double fz, kappa, alpha, gamma, fy, kya, muy; };
static const struct sedan_row sedan_rows[] = {
    { 6005.552022178979, 0, 0.05869088943009548, 0, -3903.2191898513533,
      -83081.37522748338, 0.9535570469238805 },
    { 4298.042323627484, 0, -0.0529541881219806, 0, 3128.3105278282583,
      -72490.21774128199, 1.0319368926512043 },
    { 1957.7020035800533, 0, 0, 0, -23.198626943139285, -40382.965630153565,
      1.139365572787173 },
    { 6111.044075912944, -0.18049735133254763, 0.020090826494587436, 0,
      -1645.744932146056, -83450.90998872621, 0.9487146434493111 },
    { 4912.162798891482, 0.03789417921793724, 0.09145432622349589, 0,
      -4307.771524882734, -77394.96522979382, 1.0037469103922358 },
    { 2424.860302979504, 0.35806664815244565, 0.09156144762219706, 0,
      -2447.1025245497494, -48506.421443322615, 1.1179215976998107 },
};

struct mf61_row { double fz, kappa, alpha, gamma, p, fy, kya; };
static const struct mf61_row mf61_rows[] = {
    { 2082.3226804889105, 0, 0.04802435192221938, 0, 285616.9675133527,
      -1687.8405026083572, -44887.666769359406 },
    { 5146.747745266275, 0, -0.3296546766109882, 0, 238740.52990943505,
      4776.866982986204, -116573.23781179752 },
    { 7387.140580153434, 0, -0.0529541881219806, 0, 258649.06385015493,
      6047.351354142389, -146790.16689401204 },
    { 3654.8503833932987, 0, 0.06640199639895153, 0, 270338.9844033111,
      -3462.99651380334, -79864.58875383079 },
    { 7750.636265560739, 0, 0, 0, 256579.38165910426, -91.61284373215715,
      -152021.20808269957 },
    { 5103.301218682515, 0, 0.2213879098030859, -0.07216574537120306,
      299952.83538381185, -4915.242892241172, -96079.65005269286 },
    { 10944.627244852098, 0, -0.26709935973018656, -0.05618834470360659,
      226049.6444706504, 9215.287485095014, -181082.43042166033 },
    { 1930.420386608411, -0.1536940009531726, 0.05034512081728734, 0,
      227981.36749180802, -823.1962606588036, NAN },
    { 3439.7766254700387, -0.08761517406770718, -0.16295884239429598, 0,
      230840.82814466997, 2852.050260425308, NAN },
    { 1581.0628481258584, -0.3781708949177158, 0.04291454689291908, 0,
      233702.38136944984, -366.80089855485494, NAN },
    { 10028.661167645569, -0.3240601939090312, -0.044206132214613184,
      0.013933371547829587, 268719.1234516478, 1915.1120816611387, NAN },
};

#define REL 1e-12 /* observed: <= 5e-16 */

Test(tire_reference, sedan_mfeval_rows)
{
    char b[64];
    const char *files[] = { SEDAN, as_builtin(SEDAN, b, sizeof b) };

    for (int f = 0; f < 2; f++) {
        struct tire_params t;
        setup_mf(&t, files[f], 0.0, NULL);
        for (size_t i = 0; i < sizeof sedan_rows / sizeof sedan_rows[0];
             i++) {
            const struct sedan_row *r = &sedan_rows[i];
            char what[128];
            double fx, fy;
            int side = t.mf.side;

            snprintf(what, sizeof what, "%s row %zu Fy", files[f], i + 1);
            /* The file has no RBY*, so MFeval's combined Fy
             * is the pure value; tire_forces() applies the ellipse fallback
             * instead (tire.h), which can only shrink it. */
            expect_rel(tire_fy_pure(&t, side, r->fz, r->alpha, r->gamma),
                       r->fy, REL, what);
            tire_forces(&t, side, r->fz, r->kappa, r->alpha, r->gamma, &fx,
                        &fy);
            cr_expect(fabs(fy) <= fabs(r->fy) * (1 + 1e-12),
                      "%s: combined |%g| > pure |%g|", what, fy, r->fy);
            snprintf(what, sizeof what, "%s row %zu Kya", files[f], i + 1);
            expect_rel(tire_cornering_stiffness_camber(&t, r->fz, r->gamma),
                       fabs(r->kya), REL, what);
            if (r->gamma == 0.0)
                expect_rel(tire_cornering_stiffness(&t, r->fz),
                           fabs(r->kya), REL, what);
            snprintf(what, sizeof what, "%s row %zu muy", files[f], i + 1);
            expect_rel(tire_mu_y(&t, r->fz), r->muy, REL, what);
        }
    }
}

Test(tire_reference, mf61_mfeval_rows)
{
    char b[64];
    const char *files[] = { MF61, as_builtin(MF61, b, sizeof b) };

    for (int f = 0; f < 2; f++) {
        for (size_t i = 0; i < sizeof mf61_rows / sizeof mf61_rows[0];
             i++) {
            const struct mf61_row *r = &mf61_rows[i];
            struct tire_params t;
            char what[128];
            double fx, fy;

            setup_mf(&t, files[f], r->p, NULL);
            snprintf(what, sizeof what, "%s row %zu Fy", files[f], i + 1);
            tire_forces(&t, t.mf.side, r->fz, r->kappa, r->alpha, r->gamma,
                        &fx, &fy);
            expect_rel(fy, r->fy, REL, what);
            if (r->kappa == 0.0)
                expect_rel(tire_fy_pure(&t, t.mf.side, r->fz, r->alpha,
                                        r->gamma),
                           r->fy, REL, what);
            if (!isnan(r->kya)) {
                snprintf(what, sizeof what, "%s row %zu Kya", files[f],
                         i + 1);
                expect_rel(tire_cornering_stiffness_camber(&t, r->fz,
                                                           r->gamma),
                           fabs(r->kya), REL, what);
            }
        }
    }
}

/* docs/models.md §4.3: the Sedan at the Big Car's static loads. */
struct fy_ctx { const struct tire_params *t; double fz; };
static double abs_fy_deg(const void *p, double deg)
{
    const struct fy_ctx *c = p;
    return fabs(tire_fy_pure(c->t, c->t->mf.side, c->fz, deg * MMD_RAD_PER_DEG, 0.0));
}

Test(tire_reference, sedan_big_car_loads)
{
    static const struct {
        double fz, kya, muy, fy[6], peak, peak_deg;
    } rows[] = {
        { 5216.68, 79345.0, 0.98977,
          { -1373.2, -2517.5, -4004.7, -4665.5, -4911.8, -4981.5 }, 4985.8,
          10.81 },
        { 3156.15, 59544.6, 1.08435,
          { -1026.6, -1840.5, -2800.1, -3166.4, -3279.8, -3298.0 }, 3298.4,
          9.72 },
    };
    static const double deg[6] = { 1, 2, 4, 6, 8, 10 };
    struct tire_params t;

    setup_mf(&t, SEDAN, 0.0, NULL);
    for (int i = 0; i < 2; i++) {
        struct fy_ctx c = { &t, rows[i].fz };
        double at;
        cr_expect(fabs(tire_cornering_stiffness(&t, rows[i].fz) -
                       rows[i].kya) <= 0.05, "Kya at %g", rows[i].fz);
        cr_expect(fabs(tire_mu_y(&t, rows[i].fz) - rows[i].muy) <= 5e-6,
                  "muy at %g: %g", rows[i].fz, tire_mu_y(&t, rows[i].fz));
        for (int k = 0; k < 6; k++) {
            double fy = tire_fy_pure(&t, t.mf.side, rows[i].fz,
                                     deg[k] * MMD_RAD_PER_DEG, 0.0);
            cr_expect(fabs(fy - rows[i].fy[k]) <= 0.05,
                      "Fy(%g deg) at %g: %.3f, want %.1f", deg[k],
                      rows[i].fz, fy, rows[i].fy[k]);
        }
        double peak = maximise(abs_fy_deg, &c, 5.0, 20.0, &at);
        cr_expect(fabs(peak - rows[i].peak) <= 0.05, "peak %.3f", peak);
        cr_expect(fabs(at - rows[i].peak_deg) <= 0.005, "at %.4f deg", at);
    }
}

/* ---- mirroring ----------------------------------------------------- */

static void check_mirror(const char *file)
{
    struct tire_params t;
    const double alphas[] = { -0.3, -0.05, -0.001, 0.0, 0.002, 0.07, 0.25 };
    const double gammas[] = { -0.05, 0.0, 0.03 };
    const double kappas[] = { -0.2, 0.0, 0.04, 0.3 };

    setup_mf(&t, file, 0.0, NULL);
    for (size_t i = 0; i < 7; i++)
        for (size_t j = 0; j < 3; j++) {
            double a = alphas[i], g = gammas[j], fz = 4500.0;
            double left = tire_fy_pure(&t, TIRE_LEFT, fz, a, g);
            double right = tire_fy_pure(&t, TIRE_RIGHT, fz, -a, -g);
            cr_expect_eq(left, -right, "%s Fy_L(%g,%g) = %.17g, -Fy_R(-a,-g)"
                         " = %.17g", file, a, g, left, -right);
            for (size_t k = 0; k < 4; k++) {
                double fxl, fyl, fxr, fyr;
                tire_forces(&t, TIRE_LEFT, fz, kappas[k], a, g, &fxl, &fyl);
                tire_forces(&t, TIRE_RIGHT, fz, kappas[k], -a, -g, &fxr,
                            &fyr);
                cr_expect_eq(fxl, fxr, "%s Fx mirror", file);
                cr_expect_eq(fyl, -fyr, "%s Fy mirror", file);
            }
        }
    /* The file itself is not symmetric, so the mirror did something. */
    cr_expect_neq(tire_fy_pure(&t, TIRE_LEFT, 4500.0, 0.0, 0.0),
                  tire_fy_pure(&t, TIRE_RIGHT, 4500.0, 0.0, 0.0));
}

Test(tire_mirror, left_right_exact)
{
    check_mirror(SEDAN);  /* LEFT file  */
    check_mirror(MF61);   /* RIGHT file */
    check_mirror(MF185);  /* combined-slip coefficients */
}

/* ---- one slip at many loads (tire_slip_prepare, tire_fy_slip) ------ */

/* tire_fy_slip() at one point: the force as tire_fy_pure() gives it, the
 * slope as a central difference of tire_fy_pure() does. */
static void expect_slope(const struct tire_params *t, const char *name,
                         int side, double a, double g, double fz)
{
    double h = 1e-4 * fz, slope, fd, fy;
    struct tire_slip s;

    tire_slip_prepare(t, side, a, tan(a), g, &s);
    fy = tire_fy_slip(t, &s, fz, &slope);
    fd = (tire_fy_pure(t, side, fz + h, a, g) -
          tire_fy_pure(t, side, fz - h, a, g)) / (2.0 * h);
    cr_expect_eq(fy, tire_fy_pure(t, side, fz, a, g),
                 "%s side %d alpha %g gamma %g fz %g: force", name, side, a,
                 g, fz);
    cr_expect(fabs(slope - fd) <= 1e-6 * (fabs(fd) + 0.01),
              "%s side %d alpha %g gamma %g fz %g: slope %.9g, central "
              "difference %.9g", name, side, a, g, fz, slope, fd);
}

/* The load sensitivity is the formula's own derivative in every model, on
 * both sides, with and without camber (MF61: PKY4 != 2 and MF 6.1's
 * camber-stiffness shift), and asking for it does not change the force. */
Test(tire_slip, slope_is_the_load_derivative)
{
    static const char *const names[5] = {"Sedan", "MF61", "MF185",
                                         "pacejka89", "linear"};
    static const double alphas[] = {-0.3, -0.08, -0.01, 0.0, 0.02, 0.12, 0.35};
    static const double gammas[] = {0.0, 0.04, -0.06};
    static const double loads[] = {600.0, 2500.0, 4500.0, 7000.0};
    struct tire_params t[5];
    char err[256];

    setup_mf(&t[0], SEDAN, 0.0, NULL);
    setup_mf(&t[1], MF61, 0.0, NULL);
    setup_mf(&t[2], MF185, 0.0, NULL);
    base_params(&t[3], TIRE_PACEJKA89);
    base_params(&t[4], TIRE_LINEAR);
    for (int m = 3; m < 5; m++)
        cr_assert_eq(tire_setup(&t[m], err, sizeof err, NULL, NULL), 0, "%s",
                     err);
    for (int m = 0; m < 5; m++) {
        struct tire_slip s;
        double slope = 1.0;

        for (size_t i = 0; i < sizeof alphas / sizeof *alphas; i++)
            for (size_t j = 0; j < sizeof gammas / sizeof *gammas; j++)
                for (size_t k = 0; k < sizeof loads / sizeof *loads; k++) {
                    expect_slope(&t[m], names[m], TIRE_LEFT, alphas[i],
                                 gammas[j], loads[k]);
                    expect_slope(&t[m], names[m], TIRE_RIGHT, alphas[i],
                                 gammas[j], loads[k]);
                }
        /* No load, no force, no slope. */
        tire_slip_prepare(&t[m], TIRE_LEFT, 0.1, tan(0.1), 0.0, &s);
        cr_expect_eq(tire_fy_slip(&t[m], &s, 0.0, &slope), 0.0);
        cr_expect_eq(slope, 0.0, "%s: slope at no load", names[m]);
    }
}

/* ---- linear -------------------------------------------------------- */

Test(tire_linear, sign_slope_no_limit)
{
    struct tire_params t;
    char err[256];
    double fx, fy;

    base_params(&t, TIRE_LINEAR);
    cr_assert_eq(tire_setup(&t, err, sizeof err, NULL, NULL), 0, "%s", err);
    cr_expect_eq(tire_fy_pure(&t, TIRE_LEFT, 4000.0, 0.01, 0.0), -800.0);
    cr_expect_eq(tire_fy_pure(&t, TIRE_RIGHT, 4000.0, -0.5, 0.1), 40000.0);
    tire_forces(&t, TIRE_LEFT, 4000.0, 0.2, 1.0, 0.0, &fx, &fy);
    cr_expect_eq(fx, 20000.0);
    cr_expect_eq(fy, -80000.0);
    cr_expect_eq(tire_cornering_stiffness(&t, 4000.0), 80000.0);
    cr_expect(isinf(tire_mu_y(&t, 4000.0)));
    tire_forces(&t, TIRE_LEFT, 0.0, 0.2, 0.1, 0.0, &fx, &fy);
    cr_expect(fx == 0.0 && fy == 0.0, "no load, no force");
}

/* ---- pacejka89 ----------------------------------------------------- */

struct p89_ctx { const struct tire_params *t; double fz; int x; };
static double p89_abs(const void *p, double s)
{
    const struct p89_ctx *c = p;
    double fx, fy;
    if (!c->x)
        return fabs(tire_fy_pure(c->t, TIRE_LEFT, c->fz, s, 0.0));
    tire_forces(c->t, TIRE_LEFT, c->fz, s, 0.0, 0.0, &fx, &fy);
    return fabs(fx);
}

Test(tire_pacejka89, big_car_stiffness_and_friction)
{
    /* docs/models.md §1.1 and §4 table: BCD 61626 / 53798 N/rad, mu 0.896 /
     * 0.941 at 5216.7 / 3156.2 N. */
    static const double fz[2] = { 5216.7, 3156.2 };
    static const double bcd[2] = { 61626.0, 53798.0 };
    static const double mu[2] = { 0.896, 0.941 };
    struct tire_params t;
    char err[256];

    base_params(&t, TIRE_PACEJKA89);
    cr_assert_eq(tire_setup(&t, err, sizeof err, NULL, NULL), 0, "%s", err);
    for (int i = 0; i < 2; i++) {
        struct p89_ctx c = { &t, fz[i], 0 };
        double h = 1e-6, at;
        double k = tire_cornering_stiffness(&t, fz[i]);
        double slope = (tire_fy_pure(&t, TIRE_LEFT, fz[i], -h, 0.0) -
                        tire_fy_pure(&t, TIRE_LEFT, fz[i], h, 0.0)) / (2 * h);
        cr_expect(fabs(k - bcd[i]) <= 1.0, "BCD %.2f, want %g", k, bcd[i]);
        cr_expect(fabs(slope - k) <= 1e-6 * k, "slope %.4f vs %.4f", slope,
                  k);
        cr_expect(fabs(tire_mu_y(&t, fz[i]) - mu[i]) <= 5e-4, "mu %.5f",
                  tire_mu_y(&t, fz[i]));
        /* The curve's peak is D = mu Fz (C > 1, so the sine reaches 1). */
        double peak = maximise(p89_abs, &c, 0.0, 30 * MMD_RAD_PER_DEG, &at);
        expect_rel(peak, tire_mu_y(&t, fz[i]) * fz[i], 1e-9, "Fy peak");
    }
    /* ISO signs: slip left pushes right; leaning left pushes left. */
    cr_expect_lt(tire_fy_pure(&t, TIRE_LEFT, 4000.0, 0.05, 0.0), 0.0);
    cr_expect_gt(tire_fy_pure(&t, TIRE_LEFT, 4000.0, 0.0, 0.05), 0.0);
}

Test(tire_pacejka89, longitudinal_and_mu_scale)
{
    struct tire_params t;
    char err[256];
    const double fz = 4000.0, z = 4.0;
    /* 1987 set, slip in percent: D = b1 z^2 + b2 z, BCD = (b3 z^2 + b4 z)
     * exp(-b5 z) per percent (docs/models.md §1.1). */
    const double d = -21.3 * z * z + 1144.0 * z;
    const double bcd = (49.6 * z * z + 226.0 * z) * exp(-0.069 * z) * 100.0;
    struct p89_ctx c = { &t, fz, 1 };
    double h = 1e-7, at;

    base_params(&t, TIRE_PACEJKA89);
    cr_assert_eq(tire_setup(&t, err, sizeof err, NULL, NULL), 0, "%s", err);
    double slope = (fx_at(&t, fz, h, 0.0) - fx_at(&t, fz, -h, 0.0)) / (2 * h);
    expect_rel(slope, bcd, 1e-6, "dFx/dkappa");
    expect_rel(maximise(p89_abs, &c, 0.0, 0.5, &at), d, 1e-9, "Fx peak");
    cr_expect_gt(fx_at(&t, fz, 0.05, 0.0), 0.0, "driving pushes forward");

    /* mu_scale scales the friction, not the stiffness. */
    double k1 = tire_cornering_stiffness(&t, fz), m1 = tire_mu_y(&t, fz);
    t.mu_scale = 0.5;
    cr_assert_eq(tire_setup(&t, err, sizeof err, NULL, NULL), 0, "%s", err);
    expect_rel(tire_cornering_stiffness(&t, fz), k1, 1e-15, "K at mu 0.5");
    expect_rel(tire_mu_y(&t, fz), 0.5 * m1, 1e-15, "mu at mu 0.5");
    c.x = 0;
    expect_rel(maximise(p89_abs, &c, 0.0, 40 * MMD_RAD_PER_DEG, &at), 0.5 * m1 * fz,
               1e-9, "Fy peak at mu 0.5");
}

/* ---- combined slip ------------------------------------------------- */

Test(tire_combined, mf185_reduces_fy)
{
    struct tire_params t;
    const double kappas[] = { -0.15, -0.05, -0.01, 0.01, 0.05, 0.15, 0.3 };
    const double alphas[] = { 2 * MMD_RAD_PER_DEG, 5 * MMD_RAD_PER_DEG, -4 * MMD_RAD_PER_DEG };
    struct warnings w = { 0 };

    setup_mf(&t, MF185, 0.0, &w);
    cr_expect_eq(w.n, 0, "complete file, no warning: %s", w.last);
    for (size_t i = 0; i < 3; i++) {
        double fz = 3800.0, a = alphas[i], fx, fy;
        double fy0 = tire_fy_pure(&t, t.mf.side, fz, a, 0.0);
        tire_forces(&t, t.mf.side, fz, 0.0, a, 0.0, &fx, &fy);
        cr_expect_eq(fy, fy0, "kappa = 0 is pure slip");
        for (size_t k = 0; k < 7; k++) {
            double fxp = fx_at(&t, fz, kappas[k], 0.0);
            tire_forces(&t, t.mf.side, fz, kappas[k], a, 0.0, &fx, &fy);
            cr_expect_lt(fabs(fy), fabs(fy0), "alpha %g kappa %g: |%g| vs "
                         "|%g|", a, kappas[k], fy, fy0);
            cr_expect_lt(fabs(fx), fabs(fxp), "Fx reduced by alpha");
        }
    }
}

/* The fallback: never above the pure forces or their peaks, inside the
 * ellipse of tire.h. */
static void check_fallback(const struct tire_params *t, double fz,
                           double dx, double dy)
{
    double fxpk = 0.0, fypk = 0.0;

    for (double k = -1.0; k <= 1.0; k += 0.001)
        fxpk = fmax(fxpk, fabs(fx_at(t, fz, k, 0.0)));
    for (double a = -30.0; a <= 30.0; a += 0.01)
        fypk = fmax(fypk, fabs(tire_fy_pure(t, TIRE_LEFT, fz, a * MMD_RAD_PER_DEG, 0)));
    for (double k = -0.5; k <= 0.5; k += 0.01)
        for (double a = -15.0; a <= 15.0; a += 0.25) {
            double fx, fy;
            double fx0 = fx_at(t, fz, k, 0.0);
            double fy0 = tire_fy_pure(t, TIRE_LEFT, fz, a * MMD_RAD_PER_DEG, 0.0);
            double lim = fmax(1.0, fmax(fx0 * fx0 / (dx * dx),
                                        fy0 * fy0 / (dy * dy)));
            tire_forces(t, TIRE_LEFT, fz, k, a * MMD_RAD_PER_DEG, 0.0, &fx, &fy);
            cr_assert(fabs(fx) <= fxpk * (1 + 1e-12) &&
                      fabs(fy) <= fypk * (1 + 1e-12),
                      "kappa %g alpha %g: (%g, %g) above the peaks (%g, %g)",
                      k, a, fx, fy, fxpk, fypk);
            cr_assert(fabs(fy) <= fabs(fy0) * (1 + 1e-9),
                      "Fy above pure at kappa %g alpha %g", k, a);
            cr_assert(fx * fx / (dx * dx) + fy * fy / (dy * dy) <=
                          lim * (1 + 1e-9),
                      "outside the ellipse at kappa %g alpha %g", k, a);
        }
}

Test(tire_combined, ellipse_fallback_bounded)
{
    struct tire_params t;
    struct warnings w = { 0 };
    const double fz = 5000.0;

    /* Sedan: no RBX/RBY; as shipped it says nothing (docs/models.md
     * documents it), a user's copy of it warns once, about the file;
     * Dx, Dy from the file by hand. */
    {
        struct tire_params u;
        char copy[256];

        setup_mf(&u, user_copy(SEDAN, copy, sizeof copy), 0.0, &w);
        cr_expect_eq(w.n, 1, "one warning");
        cr_expect(strstr(w.last, "combined") && strstr(w.last, "RBY1") &&
                      strstr(w.last, "your tire file") &&
                      strstr(w.last, copy) && !strstr(w.last, "tire.h"),
                  "%s", w.last);
        remove(copy);
        w.n = 0;
    }
    setup_mf(&t, SEDAN, 0.0, &w);
    cr_expect_eq(w.n, 0, "the shipped file: no warning (%s)", w.last);
    double dfz = (fz - 4850.0 * 0.81) / (4850.0 * 0.81);
    check_fallback(&t, fz, (1.1739 - 0.16395 * dfz) * fz,
                   (1.0489 - 0.18033 * dfz) * fz);

    /* pacejka89: D from a1, a2 and b1, b2 by hand. */
    base_params(&t, TIRE_PACEJKA89);
    cr_assert_eq(tire_setup(&t, w.last, sizeof w.last, NULL, NULL), 0);
    check_fallback(&t, fz, (-21.3 * 5.0 + 1144.0) * 5.0,
                   (-22.1 * 5.0 + 1011.0) * 5.0);
}

/* ---- longitudinal MF, by properties (mf_185_80R14) ----------------- */

struct fx_ctx { const struct tire_params *t; double fz, sign; };
static double fx_signed(const void *p, double k)
{
    const struct fx_ctx *c = p;
    return c->sign * fx_at(c->t, c->fz, k, 0.0);
}

Test(tire_mf_fx, mf185_zero_slope_peak)
{
    struct tire_params t;
    const double fz0 = 3800.0; /* FNOMIN, LFZO = 1 */

    setup_mf(&t, MF185, 0.0, NULL);
    for (double fz = 2000.0; fz <= 7000.0; fz += 2500.0) {
        double dfz = (fz - fz0) / fz0;
        /* mf_185_80R14.tir coefficients, all scaling factors 1. */
        double shx = -0.001779 + 0.00021808 * dfz;
        double svx = fz * (-9.9052e-006 + -2.8568e-005 * dfz);
        double kxk = fz * (19.733 + 0.093405 * dfz) * exp(0.12433 * dfz);
        double mux = 1.09 + -0.079328 * dfz;
        double h = 1e-6, at;
        struct fx_ctx pos = { &t, fz, 1.0 }, neg = { &t, fz, -1.0 };

        /* At kappa_x = kappa + SHx = 0 only the vertical shift is left. */
        expect_rel(fx_at(&t, fz, -shx, 0.0), svx, 1e-9, "Fx(-SHx) = SVx");
        cr_expect_lt(fabs(svx), 1e-3 * fz, "SVx is small");
        double slope = (fx_at(&t, fz, -shx + h, 0.0) -
                        fx_at(&t, fz, -shx - h, 0.0)) / (2 * h);
        expect_rel(slope, kxk, 1e-6, "dFx/dkappa = Kxk");
        expect_rel(maximise(fx_signed, &pos, 0.0, 0.6, &at), mux * fz + svx,
                   1e-9, "drive peak = mux Fz + SVx");
        expect_rel(maximise(fx_signed, &neg, -0.6, 0.0, &at),
                   mux * fz - svx, 1e-9, "brake peak = mux Fz - SVx");
    }
}

/* ---- parser -------------------------------------------------------- */

static int parse(const char *text, struct tire_mf *mf, char *err,
                 size_t n)
{
    return tire_mf_parse(mf, text, strlen(text), "mem.tir", err, n);
}

static void expect_parse_error(const char *text, const char *where,
                               const char *why)
{
    struct tire_mf mf;
    char err[512] = "";
    cr_expect_eq(parse(text, &mf, err, sizeof err), -1, "accepted: %s", text);
    cr_expect(strstr(err, where) != NULL, "'%s' lacks '%s'", err, where);
    cr_expect(strstr(err, why) != NULL, "'%s' lacks '%s'", err, why);
}

Test(tire_parser, errors_name_file_and_line)
{
    const char *head = "[MODEL]\nFITTYP = 61\n";
    char buf[512];

    snprintf(buf, sizeof buf, "%s[VERTICAL]\nFNOMIN 4000\n", head);
    expect_parse_error(buf, "mem.tir:4:", "KEY = value");
    snprintf(buf, sizeof buf, "%s[VERTICAL]\nFNOMIN = 4x00 $ load\n", head);
    expect_parse_error(buf, "mem.tir:4:", "not a number");
    snprintf(buf, sizeof buf, "%s[VERTICAL]\nFNOMIN = 'heavy'\n", head);
    expect_parse_error(buf, "mem.tir:4:", "number");
    snprintf(buf, sizeof buf, "%s[VERTICAL]\nFNOMIN =\n", head);
    expect_parse_error(buf, "mem.tir:4:", "no value");
    snprintf(buf, sizeof buf, "%sTYRESIDE = 'LEFT\n", head);
    expect_parse_error(buf, "mem.tir:3:", "unterminated");
    snprintf(buf, sizeof buf, "%sTYRESIDE = 'UP'\n", head);
    expect_parse_error(buf, "mem.tir:3:", "TYRESIDE");
    snprintf(buf, sizeof buf, "%s[VERTICAL]\nFNOMIN = 1\r\nFNOMIN = 2\n",
             head);
    expect_parse_error(buf, "mem.tir:5:", "first at line 4");
    expect_parse_error("[MODEL\nFITTYP = 61\n", "mem.tir:1:", "section");
    expect_parse_error("FITTYP = 61\n", "mem.tir:1:", "before the first");
    expect_parse_error("[MODEL]\nFITTYP = 52\n", "mem.tir:2:", "FITTYP 52");
    expect_parse_error("[MODEL]\nPROPERTY_FILE_FORMAT = 'USER'\n", "mem.tir",
                       "FITTYP");
}

Test(tire_parser, syntax_and_defaults)
{
    const char *text =
        "$ comment\n"
        "! another\n"
        "[UNITS]\n"
        "MASS = 'kg'   $ a string here\n"
        "[MODEL]\n"
        "PROPERTY_FILE_FORMAT ='PAC2002'\n"
        "TYRESIDE = 'RIGHT'  $ side\n"
        "[SHAPE]\n"
        "{radial width}\n"
        " 1.0 0.0\n"
        " 0.9 1.0\n"
        "[INERTIA]\n"
        "MASS = 9.3\n"
        "[LATERAL_COEFFICIENTS]\n"
        "FNOMIN = 1        $ wrong section: not the nominal load\n"
        "PKY1\t=\t-1.5e+001\r\n"
        "[VERTICAL]\n"
        "FNOMIN = 4000\n"
        "[SCALING_COEFFICIENTS]\n"
        "LMUY = 0.9\n";
    struct tire_mf mf;
    char err[512] = "";

    cr_assert_eq(parse(text, &mf, err, sizeof err), 0, "%s", err);
    cr_expect_eq(mf.fittyp, 6);
    cr_expect_eq(mf.side, TIRE_RIGHT);
    cr_expect_eq(mf.fnomin, 4000.0);
    cr_expect_eq(mf.pky1, -15.0);
    cr_expect_eq(mf.lmuy, 0.9);
    cr_expect_eq(mf.lky, 1.0, "absent scaling factor is 1");
    cr_expect_eq(mf.pdy1, 0.0, "absent coefficient is 0");
    cr_expect(!mf.has_combined_x && !mf.has_combined_y);
}

Test(tire_parser, shipped_files_crlf_and_builtin)
{
    struct tire_mf disk, mem, emb;
    char err[512] = "";
    FILE *f = fopen(SEDAN, "rb");
    char *text = malloc(1 << 16), *lf;
    size_t n, m = 0;

    cr_assert(f && text);
    n = fread(text, 1, (1 << 16) - 1, f);
    fclose(f);
    cr_assert(memchr(text, '\r', n), "the shipped file is CRLF");
    lf = malloc(n + 1);
    for (size_t i = 0; i < n; i++)
        if (text[i] != '\r')
            lf[m++] = text[i];
    cr_assert_eq(tire_mf_load(&disk, SEDAN, err, sizeof err), 0, "%s", err);
    cr_assert_eq(tire_mf_parse(&mem, lf, m, "lf", err, sizeof err), 0, "%s",
                 err);
    cr_assert_eq(tire_mf_load(&emb, "builtin:Sedan_Pac02Tire.tir", err,
                              sizeof err), 0, "%s", err);
    /* the file on disk is the shipped one, the LF copy in memory not */
    cr_expect(disk.shipped && emb.shipped && !mem.shipped);
    mem.shipped = disk.shipped;
    cr_expect(memcmp(&disk, &mem, sizeof disk) == 0, "CRLF = LF");
    cr_expect(memcmp(&disk, &emb, sizeof disk) == 0, "disk = builtin");
    free(text);
    free(lf);

    cr_expect_eq(disk.fittyp, 6);
    cr_expect_eq(disk.side, TIRE_LEFT);
    cr_expect_eq(disk.lfzo, 0.81);
    cr_expect_eq(disk.pky1, -21.92);
    cr_expect_eq(disk.vertical_stiffness, 280835.2941);
    cr_expect(!disk.has_combined_x && !disk.has_combined_y);

    cr_assert_eq(tire_mf_load(&disk, MF61, err, sizeof err), 0, "%s", err);
    cr_expect_eq(disk.fittyp, 61);
    cr_expect_eq(disk.side, TIRE_RIGHT);
    cr_expect_eq(disk.nompres, 260000.0);
    cr_expect_eq(disk.pky4, 2.7364);
    cr_expect_eq(disk.rby4, 1747.3832);
    cr_expect(disk.has_combined_x && disk.has_combined_y);

    cr_assert_eq(tire_mf_load(&disk, MF185, err, sizeof err), 0, "%s", err);
    cr_expect_eq(disk.fittyp, 6);
    cr_expect_eq(disk.vertical_stiffness, 1.75e5);
    cr_expect_eq(disk.rvy5, 1.9);
    cr_expect(disk.has_combined_x && disk.has_combined_y);
}

/* ---- setup --------------------------------------------------------- */

static void expect_setup_error(struct tire_params *t, const char *why)
{
    char err[1400] = "";
    cr_expect_eq(tire_setup(t, err, sizeof err, NULL, NULL), -1,
                 "accepted (%s)", why);
    cr_expect(strstr(err, why) != NULL, "'%s' lacks '%s'", err, why);
}

Test(tire_setup, rejects_bad_parameters)
{
    struct tire_params t;

    base_params(&t, TIRE_MF);
    snprintf(t.file, sizeof t.file, "no/such/tire.tir");
    expect_setup_error(&t, "no/such/tire.tir: cannot open");
    snprintf(t.file, sizeof t.file, "builtin:Nope.tir");
    expect_setup_error(&t, "Sedan_Pac02Tire.tir");
    t.file[0] = '\0';
    expect_setup_error(&t, ".tir file");
    /* A parse error through tire_setup() names the path and line. */
    char path[] = "/tmp/test_tire_XXXXXX";
    int fd = mkstemp(path);
    cr_assert(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs("[MODEL]\r\nFITTYP = 61\r\n[VERTICAL]\r\nFNOMIN == 1\r\n", f);
    fclose(f);
    snprintf(t.file, sizeof t.file, "%s", path);
    char where[64];
    snprintf(where, sizeof where, "%s:4: FNOMIN", path);
    expect_setup_error(&t, where);
    remove(path);

    base_params(&t, TIRE_LINEAR);
    t.cornering_stiffness = 0.0;
    expect_setup_error(&t, "cornering_stiffness");
    base_params(&t, TIRE_PACEJKA89);
    t.mu_scale = 0.0;
    expect_setup_error(&t, "mu_scale");
    base_params(&t, TIRE_PACEJKA89);
    t.vertical_stiffness = -1.0;
    expect_setup_error(&t, "vertical_stiffness");
    base_params(&t, 7);
    expect_setup_error(&t, "model");
}

Test(tire_setup, overrides_and_scales)
{
    struct tire_params t, t2;
    struct warnings w = { 0 };

    setup_mf(&t, SEDAN, 0.0, NULL);
    cr_expect_eq(t.vertical_stiffness, 220000.0, "vehicle value kept");
    cr_expect_eq(t.mf.vertical_stiffness, 280835.2941, "file value kept");

    /* MF 5.2 has no pressure terms: warned and ignored. */
    setup_mf(&t2, SEDAN, 250000.0, &w);
    cr_expect_eq(w.n, 1, "the pressure warning (the shipped file's missing "
                 "combined slip is documented, not warned about)");
    cr_expect(strstr(w.last, "pressure") != NULL, "%s", w.last);
    cr_expect_eq(tire_fy_pure(&t2, TIRE_LEFT, 4000, 0.05, 0),
                 tire_fy_pure(&t, TIRE_LEFT, 4000, 0.05, 0));

    /* MF 6.1: pressure 0 means INFLPRES (= NOMPRES here). */
    setup_mf(&t, MF61, 0.0, NULL);
    setup_mf(&t2, MF61, 260000.0, NULL);
    cr_expect_eq(tire_mu_y(&t, 5000.0), tire_mu_y(&t2, 5000.0));
    cr_expect_eq(tire_cornering_stiffness(&t, 5000.0),
                 tire_cornering_stiffness(&t2, 5000.0));

    /* mu_scale multiplies LMUY: muy scales, Kya does not. */
    base_params(&t2, TIRE_MF);
    t2.mu_scale = 0.7;
    snprintf(t2.file, sizeof t2.file, "%s", MF61);
    cr_assert_eq(tire_setup(&t2, w.last, sizeof w.last, NULL, NULL), 0);
    expect_rel(tire_mu_y(&t2, 5000.0), 0.7 * tire_mu_y(&t, 5000.0), 1e-15,
               "muy scaled");
    expect_rel(tire_cornering_stiffness(&t2, 5000.0),
               tire_cornering_stiffness(&t, 5000.0), 1e-15, "Kya kept");

    /* No load, no force. */
    double fx, fy;
    tire_forces(&t, TIRE_RIGHT, 0.0, 0.1, 0.1, 0.0, &fx, &fy);
    cr_expect(fx == 0.0 && fy == 0.0);
    cr_expect_eq(tire_fy_pure(&t, TIRE_RIGHT, -10.0, 0.1, 0.0), 0.0);
}

/* ---- The MF scaling factors as vehicle parameters -------------------- */

#include "vehicle_model.h"

/* Kya of the Sedan file (MF 5.2, gamma = 0), transcribed here from
 * docs/models.md §1.2 with the file's PKY1, PKY2, FNOMIN, LFZO and LKY:
 * PKY1 Fz0' sin(2 atan(Fz / (PKY2 Fz0'))) LKY. */
static double sedan_kya(double fz)
{
    double fz0 = 4850.0 * 0.81;

    return fabs(-21.92 * fz0 * sin(2.0 * atan(fz / (2.0012 * fz0))) * 1.0);
}

/* A shared-vehicle instance (the 3-DOF's table) with `n` settings, set
 * up; its accepted parameters and derived values are returned. */
static struct vehicle_model *scaled_car(const char *const (*kv)[2], size_t n)
{
    char err[1600] = "";
    struct vehicle_model *v = vehicle_model_create(
        sizeof *v, NULL, "test", VEHICLE_USER_14DOF, 0, err, sizeof err);
    struct vehicle_params p;
    struct vehicle_derived d;

    cr_assert_not_null(v, "%s", err);
    for (size_t i = 0; i < n; i++)
        cr_assert_eq(vehicle_model_set_param(v, kv[i][0], kv[i][1], err,
                                             sizeof err), 0, "%s", err);
    cr_assert_eq(vehicle_model_prepare(v, &p, &d, err, sizeof err), 0, "%s",
                 err);
    vehicle_model_accept(v, &p, &d);
    return v;
}

Test(tire_scale, lky_scales_the_front_cornering_stiffness_at_the_static_load)
{
    static const char *const lky[][2] = {{"tire.front.scale.lky", "1.3"}};
    struct vehicle_model *v;
    /* the Big Car's static loads, from its Table 3 values */
    double m = 1527 + 100 + 80, L = 2.69, a = 1.014, b = L - a;
    double fz_front = m * MMD_GRAVITY * b / (2 * L);
    double fz_rear = m * MMD_GRAVITY * a / (2 * L);

    /* the transcription reproduces MFeval's Kya rows first */
    for (size_t i = 0; i < sizeof sedan_rows / sizeof sedan_rows[0]; i++)
        if (sedan_rows[i].gamma == 0.0)
            expect_rel(sedan_kya(sedan_rows[i].fz), fabs(sedan_rows[i].kya),
                       REL, "transcribed Kya");
    v = scaled_car(lky, 1);
    expect_rel(v->d.fz_static[0], fz_front, 1e-12, "front static load");
    expect_rel(tire_cornering_stiffness(&v->p.tire[0], fz_front),
               1.3 * sedan_kya(fz_front), REL, "front Kya at LKY 1.3");
    expect_rel(tire_cornering_stiffness(&v->p.tire[1], fz_rear),
               sedan_kya(fz_rear), REL, "rear Kya untouched");
    vehicle_model_destroy(v);
}

Test(tire_scale, lmuy_scales_the_peak_friction_and_every_factor_arrives)
{
    static const char *const kv[][2] = {
        {"tire.front.scale.lmuy", "0.8"}, {"tire.front.scale.lcy", "1.1"},
        {"tire.front.scale.ley", "0.5"},  {"tire.front.scale.lhy", "0"},
        {"tire.front.scale.lvy", "2"},    {"tire.front.scale.lkx", "1.2"},
        {"tire.front.scale.lmux", "0.9"}, {"tire.front.scale.lcx", "1.05"},
        {"tire.front.mu_scale", "0.5"}};
    struct vehicle_model *v = scaled_car(kv, sizeof kv / sizeof kv[0]);
    const struct tire_mf *f = &v->p.tire[0].mf, *r = &v->p.tire[1].mf;

    for (size_t i = 0; i < sizeof sedan_rows / sizeof sedan_rows[0]; i++)
        expect_rel(tire_mu_y(&v->p.tire[0], sedan_rows[i].fz),
                   0.8 * 0.5 * sedan_rows[i].muy, REL, "front muy");
    /* the Sedan file's own factors are all 1 but LFZO */
    cr_expect_eq(f->lcy, 1.1);
    cr_expect_eq(f->ley, 0.5);
    cr_expect_eq(f->lhy, 0.0);
    cr_expect_eq(f->lvy, 2.0);
    cr_expect_eq(f->lkx, 1.2);
    cr_expect_eq(f->lmux, 0.9);
    cr_expect_eq(f->lcx, 1.05);
    cr_expect_eq(r->lcy, 1.0);
    cr_expect_eq(r->lmuy, 1.0);
    vehicle_model_destroy(v);
}
