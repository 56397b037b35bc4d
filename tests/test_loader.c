/*
 * test_loader.c -- the plugin loader, its descriptor checks and
 * `mmd plugin`.
 *
 * The broken plugins in tests/plugins/ each carry one flaw; every flaw must
 * be refused with its own message naming the file.  Hand-made descriptors
 * (mutated copies of the good plugin's) reach the checks the plugins do
 * not.  The CLI tests run BUILD/mmd; the export test needs the shipped
 * BUILD/plugins/bicycle3dof.so.
 */
#include <criterion/criterion.h>

#include <dirent.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "model/call.h"
#include "model/loader.h"
#include "model/model.h"
#include "plugin/plugin_info.h"
#include "cli.h"

#define TP BUILD_DIR "/tests/plugins/"
#define MMD BUILD_DIR "/mmd"

static char err[4096];

/* Open must fail, leave the struct closed and name `file` in the message;
 * returns the message. */
static const char *open_fails(const char *spec, const char *file)
{
    struct mmd_plugin pl;

    err[0] = '\0';
    cr_assert_eq(mmd_plugin_open(&pl, spec, err, sizeof err), -1,
                 "%s loaded but should not", spec);
    cr_assert_null(pl.handle);
    cr_assert_null(pl.model);
    cr_assert(strstr(err, file), "message does not name %s: %s", file, err);
    return err;
}

static void expect_fail(const char *spec, const char *file,
                        const char *phrase)
{
    const char *msg = open_fails(spec, file);

    cr_assert(strstr(msg, phrase), "expected '%s' in: %s", phrase, msg);
}

static void open_ok(struct mmd_plugin *pl, const char *spec)
{
    err[0] = '\0';
    cr_assert_eq(mmd_plugin_open(pl, spec, err, sizeof err), 0,
                 "%s: %s", spec, err);
    cr_assert_not_null(pl->handle);
    cr_assert_not_null(pl->model);
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);

    return n >= k && strcmp(s + n - k, suffix) == 0;
}

static void copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
    char buf[65536];
    size_t n;

    cr_assert(in && out, "copy %s -> %s", from, to);
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        cr_assert_eq(fwrite(buf, 1, n, out), n);
    fclose(in);
    cr_assert_eq(fclose(out), 0);
}

static void make_temp_dir(char *dir, size_t len)
{
    snprintf(dir, len, "/tmp/mmd-test-loader-XXXXXX");
    cr_assert_not_null(mkdtemp(dir));
}

/* Remove a temporary directory and the plain files in it. */
static void remove_dir(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char path[PATH_MAX];

    if (!d)
        return;
    while ((e = readdir(d)))
        if (e->d_name[0] != '.') {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            unlink(path);
        }
    closedir(d);
    rmdir(dir);
}

/* ------------------------------------------------------------------ */
/* A good plugin */

Test(loader, good_plugin_loads)
{
    struct mmd_plugin pl;

    open_ok(&pl, TP "good.so");
    cr_expect_str_eq(pl.model->name, "good");
    cr_expect_eq(pl.index, 0);
    cr_expect_eq(pl.path[0], '/', "path should be absolute: %s", pl.path);
    cr_expect(ends_with(pl.path, "/tests/plugins/good.so"), "%s", pl.path);
    cr_expect_eq(pl.model->n_states, 3);
    mmd_plugin_close(&pl);
    cr_expect_null(pl.handle);
    cr_expect_null(pl.model);
}

/* The fixture other tests rely on is right: at the closed-form steady state
 * of the linear bicycle (docs/models.md §3.1, Gillespie ch. 6) with the Big Car
 * defaults, vy and r are stationary and ay = V r. */
Test(loader, good_plugin_is_a_linear_bicycle)
{
    const double m = 1707, L = 2.69, a = 1.014, b = L - a, cf = 158690,
                 cr = 119089, V = 19.444, delta = 0.02;
    const double denom = 1 + m / (L * L) * (b / cf - a / cr) * V * V;
    const double r = (V / L) / denom * delta;
    const double beta = (b / L - m * a * V * V / (cr * L * L)) / denom * delta;
    struct mmd_host host = {MMD_ABI_VERSION_MAJOR, sizeof host, NULL, NULL};
    struct mmd_plugin pl;
    const struct mmd_model *mo;
    struct mmd_constants k;
    double x[3] = {V, V * beta, r}, u[MMD_NUM_INPUTS] = {delta, 0, 0};
    double xdot[3], y[MMD_NUM_STD_OUTPUTS + 2];
    void *inst;

    open_ok(&pl, TP "good.so");
    mo = pl.model;
    inst = mo->create(&host, err, sizeof err);
    cr_assert_not_null(inst, "%s", err);
    cr_assert_eq(mo->get_constants(inst, &k), 0);
    cr_expect_float_eq(k.mass, m, 1e-12);
    cr_expect_float_eq(k.cg_to_front, a, 1e-12);
    cr_assert_eq(mo->derivatives(inst, 0, x, u, xdot), 0);
    cr_assert_eq(mo->outputs(inst, 0, x, u, y), 0);
    /* Scales: the front axle force at this steer, and its moment. */
    cr_expect(fabs(xdot[1]) < 1e-9 * cf * delta / m, "dvy/dt = %g", xdot[1]);
    cr_expect(fabs(xdot[2]) < 1e-9 * a * cf * delta / 2901, "dr/dt = %g",
              xdot[2]);
    cr_expect_float_eq(y[MMD_OUT_AY], V * r, 1e-9 * V * r);
    cr_expect_float_eq(y[MMD_OUT_FY_FRONT] + y[MMD_OUT_FY_REAR],
                       m * y[MMD_OUT_AY], 1e-6);
    mo->destroy(inst);
    mmd_plugin_close(&pl);
}

/* ------------------------------------------------------------------ */
/* Every flaw has its own message */

Test(loader, missing_path)
{
    const char *msg = open_fails(TP "nope.so", "nope.so");

    cr_expect(strstr(msg, "not found"), "%s", msg);
    cr_expect(strstr(msg, "searched: " TP "nope.so"), "%s", msg);
}

Test(loader, missing_name_lists_places_searched)
{
    const char *msg;

    setenv("MMD_PLUGIN_PATH", "/nonexistent-mmd-dir-1:/nonexistent-mmd-dir-2",
           1);
    msg = open_fails("no_such_model_q", "no_such_model_q.so");
    cr_expect(strstr(msg, "not found"), "%s", msg);
    cr_expect(strstr(msg, "/nonexistent-mmd-dir-1/no_such_model_q.so, "
                          "/nonexistent-mmd-dir-2/no_such_model_q.so"),
              "%s", msg);
    /* The test binary lives in BUILD/tests: its plugins folder and the
     * build's own come after MMD_PLUGIN_PATH. */
    cr_expect(strstr(msg, "/tests/plugins/no_such_model_q.so"), "%s", msg);
    cr_expect(strstr(msg, "/tests/../plugins/no_such_model_q.so"), "%s", msg);
}

Test(loader, text_file_is_not_a_shared_object)
{
    char dir[64], path[128];
    const char *msg, *why;
    FILE *f;

    make_temp_dir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/fake.so", dir);
    f = fopen(path, "w");
    cr_assert_not_null(f);
    fputs("this is a text file, not an ELF shared object\n", f);
    fclose(f);
    msg = open_fails(path, "fake.so");
    why = strstr(msg, "not a shared object that can be loaded: ");
    cr_expect(why, "%s", msg);
    /* dlerror()'s reason follows */
    cr_expect(why && strlen(why) > strlen("not a shared object that can be "
                                          "loaded: "),
              "%s", msg);
    remove_dir(dir);
}

Test(loader, no_entry_symbol)
{
    expect_fail(TP "not_a_plugin.so", "not_a_plugin.so",
                "no mmd_model_get symbol");
}

Test(loader, no_model_at_index)
{
    const char *msg = open_fails(TP "two_models.so:5", "two_models.so");

    cr_expect(strstr(msg, "no model at index 5: the file holds 2 (0..1)"),
              "%s", msg);
}

Test(loader, abi_major_mismatch_states_both_versions)
{
    const char *msg = open_fails(TP "abi_major2.so", "abi_major2.so");

    cr_expect(strstr(msg, "ABI major version mismatch"), "%s", msg);
    cr_expect(strstr(msg, "built for ABI 2."), "%s", msg);
    cr_expect(strstr(msg, "implements ABI 1."), "%s", msg);
}

Test(loader, struct_too_small)
{
    expect_fail(TP "small_struct.so", "small_struct.so",
                "descriptor struct_size 16 is too small");
}

Test(loader, zero_states)
{
    expect_fail(TP "zero_states.so", "zero_states.so",
                "malformed descriptor: n_states is 0");
}

Test(loader, duplicate_state_names)
{
    expect_fail(TP "dup_state_names.so", "dup_state_names.so",
                "malformed descriptor: states[1].name 'vx' duplicates "
                "states[0]");
}

Test(loader, bad_nominal)
{
    expect_fail(TP "bad_nominal.so", "bad_nominal.so",
                "malformed descriptor: states[0] 'vx': nominal = 0, must be "
                "finite and > 0");
}

Test(loader, empty_state_name)
{
    expect_fail(TP "empty_name.so", "empty_name.so",
                "malformed descriptor: states[0].name is empty");
}

Test(loader, null_function)
{
    expect_fail(TP "null_function.so", "null_function.so",
                "malformed descriptor: function pointer derivatives is NULL");
}

Test(loader, default_outside_range)
{
    expect_fail(TP "bad_default.so", "bad_default.so",
                "malformed descriptor: params[0] 'vehicle.mass': "
                "default_value 50000 is outside its range [100, 10000]");
}

/* Each message's key phrase appears in its own message only. */
Test(loader, messages_are_distinct)
{
    char fake[128], dir[64];
    const struct {
        const char *spec, *phrase;
    } c[] = {
        {TP "nope.so", "not found"},
        {fake, "not a shared object"},
        {TP "not_a_plugin.so", "symbol"},
        {TP "two_models.so:5", "no model at index"},
        {TP "abi_major2.so", "ABI major"},
        {TP "small_struct.so", "struct_size"},
        {TP "zero_states.so", "n_states"},
        {TP "dup_state_names.so", "duplicates"},
        {TP "bad_nominal.so", "nominal"},
        {TP "empty_name.so", "is empty"},
        {TP "null_function.so", "function pointer"},
        {TP "bad_default.so", "outside its range"},
    };
    enum { N = sizeof c / sizeof c[0] };
    char msg[N][1024];
    struct mmd_plugin pl;
    FILE *f;

    make_temp_dir(dir, sizeof dir);
    snprintf(fake, sizeof fake, "%s/fake.so", dir);
    f = fopen(fake, "w");
    cr_assert_not_null(f);
    fputs("text\n", f);
    fclose(f);
    for (int i = 0; i < N; i++)
        cr_assert_eq(mmd_plugin_open(&pl, c[i].spec, msg[i], sizeof msg[i]),
                     -1, "%s", c[i].spec);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            cr_expect_eq(strstr(msg[j], c[i].phrase) != NULL, i == j,
                         "'%s' in message %d: %s", c[i].phrase, j, msg[j]);
    remove_dir(dir);
}

/* ------------------------------------------------------------------ */
/* Finding plugins by name, and ":K" */

Test(loader, plugin_path_is_searched_first)
{
    char a[64], b[64], path[128], env[160];
    char want[PATH_MAX];
    struct mmd_plugin pl;

    make_temp_dir(a, sizeof a);
    make_temp_dir(b, sizeof b);
    snprintf(path, sizeof path, "%s/pathgood.so", b);
    copy_file(TP "good.so", path);
    cr_assert_not_null(realpath(path, want));
    /* An empty entry is skipped; b is reached after a. */
    snprintf(env, sizeof env, "%s::%s", a, b);
    setenv("MMD_PLUGIN_PATH", env, 1);
    open_ok(&pl, "pathgood");
    cr_expect_str_eq(pl.path, want);
    cr_expect_str_eq(pl.model->name, "good");
    mmd_plugin_close(&pl);

    /* A good.so in a shadows BUILD/tests/plugins/good.so. */
    snprintf(path, sizeof path, "%s/good.so", a);
    copy_file(TP "two_models.so", path);
    open_ok(&pl, "good:1");
    cr_expect_str_eq(pl.model->name, "lag_slow");
    cr_expect_eq(pl.index, 1);
    mmd_plugin_close(&pl);
    remove_dir(a);
    remove_dir(b);
}

Test(loader, name_found_beside_the_executable)
{
    struct mmd_plugin pl;

    unsetenv("MMD_PLUGIN_PATH");
    open_ok(&pl, "two_models");
    cr_expect(ends_with(pl.path, "/tests/plugins/two_models.so"), "%s",
              pl.path);
    mmd_plugin_close(&pl);
}

Test(loader, index_selects_the_model)
{
    const char *want[] = {"lag_fast", "lag_fast", "lag_slow"};
    const char *spec[] = {TP "two_models.so", TP "two_models.so:0",
                          TP "two_models.so:1"};
    struct mmd_plugin pl;

    for (int i = 0; i < 3; i++) {
        open_ok(&pl, spec[i]);
        cr_expect_str_eq(pl.model->name, want[i], "%s", spec[i]);
        cr_expect_eq(pl.index, (uint32_t)(i == 2));
        mmd_plugin_close(&pl);
    }
    expect_fail(TP "two_models.so:99999999999", "99999999999", "too large");
}

/* A plain name that is no file stem finds the model by its descriptor
 * name: lag_slow is model 1 of two_models.so. */
Test(loader, name_found_by_descriptor_name)
{
    struct mmd_plugin pl;

    unsetenv("MMD_PLUGIN_PATH");
    open_ok(&pl, "lag_slow");
    cr_expect(ends_with(pl.path, "/tests/plugins/two_models.so"), "%s",
              pl.path);
    cr_expect_eq(pl.index, 1);
    cr_expect_str_eq(pl.model->name, "lag_slow");
    mmd_plugin_close(&pl);
    /* the stem wins over a descriptor name: good.so is "good" */
    open_ok(&pl, "good");
    cr_expect(ends_with(pl.path, "/tests/plugins/good.so"), "%s", pl.path);
    mmd_plugin_close(&pl);
    /* with an explicit :K only stems are looked up */
    expect_fail("lag_slow:1", "lag_slow", "not found");
}

/* Two files serving a model of that name: refused, both listed. */
Test(loader, ambiguous_descriptor_name_lists_every_file)
{
    char dir[64], a[128], b[128], ra[PATH_MAX], rb[PATH_MAX];
    const char *msg;

    make_temp_dir(dir, sizeof dir);
    snprintf(a, sizeof a, "%s/first.so", dir);
    snprintf(b, sizeof b, "%s/second.so", dir);
    copy_file(TP "two_models.so", a);
    copy_file(TP "two_models.so", b);
    cr_assert_not_null(realpath(a, ra));
    cr_assert_not_null(realpath(b, rb));
    setenv("MMD_PLUGIN_PATH", dir, 1);
    msg = open_fails("lag_fast", "lag_fast");
    cr_expect(strstr(msg, "ambiguous"), "%s", msg);
    cr_expect(strstr(msg, ra) && strstr(msg, rb), "%s", msg);
    cr_expect(strstr(msg, "/tests/plugins/two_models.so:0"), "%s", msg);
    unsetenv("MMD_PLUGIN_PATH");
    remove_dir(dir);
}

/* Names the host keeps: refused by the loader (and by every command). */
Test(loader, reserved_names_refused)
{
    expect_fail(TP "reserved_outputs.so", "reserved_outputs.so",
                "malformed descriptor: extra_outputs[0].name 'beta' is "
                "reserved: the host writes 'beta_deg'");
    expect_fail(TP "host_section_param.so", "host_section_param.so",
                "malformed descriptor: params[10].name "
                "'controller.bandwidth' is in the host's [controller] "
                "section");
}

/* ------------------------------------------------------------------ */
/* mmd_model_validate on hand-made descriptors */

struct fixture {
    struct mmd_plugin pl;
    struct mmd_model d;
    struct mmd_var states[3], outs[2];
    struct mmd_param params[11];
};

/* A valid descriptor with private, writable copies of the good plugin's
 * tables, for one flaw at a time. */
static void fixture_open(struct fixture *f)
{
    open_ok(&f->pl, TP "good.so");
    f->d = *f->pl.model;
    cr_assert_eq(f->d.n_states, 3);
    cr_assert_eq(f->d.n_params, 11);
    cr_assert_eq(f->d.n_extra_outputs, 2);
    memcpy(f->states, f->d.states, sizeof f->states);
    memcpy(f->params, f->d.params, sizeof f->params);
    memcpy(f->outs, f->d.extra_outputs, sizeof f->outs);
    f->d.states = f->states;
    f->d.params = f->params;
    f->d.extra_outputs = f->outs;
    cr_assert_eq(mmd_model_validate(&f->d, err, sizeof err), 0, "%s", err);
}

static void expect_invalid(const struct mmd_model *d, const char *phrase)
{
    err[0] = '\0';
    cr_expect_eq(mmd_model_validate(d, err, sizeof err), -1,
                 "accepted; expected '%s'", phrase);
    cr_expect(strstr(err, phrase), "expected '%s' in: %s", phrase, err);
}

Test(validate, identity_and_layout)
{
    struct fixture f;
    struct mmd_model d;

    fixture_open(&f);
    expect_invalid(NULL, "descriptor pointer is NULL");
    d = f.d, d.abi_major = 3;
    expect_invalid(&d, "built for ABI 3.");
    d = f.d, d.struct_size = (uint32_t)offsetof(struct mmd_model, outputs);
    expect_invalid(&d, "struct_size");
    d = f.d, d.id = "";
    expect_invalid(&d, "malformed descriptor: id is empty");
    d = f.d, d.name = NULL;
    expect_invalid(&d, "malformed descriptor: name is NULL");
    d = f.d, d.name = "my model";
    expect_invalid(&d, "name 'my model' does not match");
    d = f.d, d.id = "org/mmd";
    expect_invalid(&d, "id 'org/mmd' does not match");
    d = f.d, d.name = ".hidden";
    expect_invalid(&d, "name '.hidden' does not match");
    d = f.d, d.version = "";
    expect_invalid(&d, "version is empty");
    d = f.d, d.description = NULL;
    expect_invalid(&d, "description is NULL");
    d = f.d, d.states = NULL;
    expect_invalid(&d, "states is NULL but n_states = 3");
    d = f.d, d.n_params = 1, d.params = NULL;
    expect_invalid(&d, "params is NULL but n_params = 1");
    /* A newer minor version with a bigger descriptor is fine. */
    d = f.d, d.abi_minor = 7, d.struct_size += 64;
    cr_expect_eq(mmd_model_validate(&d, err, sizeof err), 0, "%s", err);
    mmd_plugin_close(&f.pl);
}

static int poison_velocities(void *inst, const double *x, double *v)
{
    (void)inst; (void)x; (void)v;
    return -1;
}

/* A 1.0 descriptor ends before the 1.1 field: it loads, and the host
 * never reads what lies past struct_size. */
Test(validate, minor_version_fields_read_only_when_covered)
{
    struct fixture f;
    struct mmd_model d;

    fixture_open(&f);
    d = f.d;
    d.abi_minor = 0;
    d.velocities = poison_velocities;
    d.struct_size = (uint32_t)offsetof(struct mmd_model, velocities);
    cr_expect_eq(mmd_model_validate(&d, err, sizeof err), 0, "%s", err);
    cr_expect_null(MMD_MODEL_FIELD(&d, velocities));
    d.struct_size = (uint32_t)sizeof d;
    cr_expect_eq(MMD_MODEL_FIELD(&d, velocities), poison_velocities);
    mmd_plugin_close(&f.pl);
}

static void *poison_create2(const struct mmd_model *self,
                            const struct mmd_host *host, char *why,
                            size_t whylen)
{
    (void)self; (void)host;
    snprintf(why, whylen, "poison create2");
    return NULL;
}

/* A 1.1 descriptor ends before create2: mmd_model_create calls create()
 * and never what lies past struct_size; a 1.2 one with create2 gets it
 * called instead, and may then leave create NULL. */
Test(validate, create2_read_only_when_covered)
{
    struct fixture f;
    struct mmd_model d;
    void *inst;

    fixture_open(&f);
    d = f.d;
    d.abi_minor = 1;
    d.create2 = poison_create2;
    d.struct_size = (uint32_t)offsetof(struct mmd_model, create2);
    cr_expect_eq(mmd_model_validate(&d, err, sizeof err), 0, "%s", err);
    cr_expect_null(MMD_MODEL_FIELD(&d, create2));
    inst = mmd_model_create(&d, NULL, err, sizeof err);
    cr_assert_not_null(inst, "%s", err);
    d.destroy(inst);

    d.struct_size = (uint32_t)sizeof d;
    err[0] = '\0';
    cr_expect_null(mmd_model_create(&d, NULL, err, sizeof err));
    cr_expect_str_eq(err, "poison create2");
    d.create = NULL;
    cr_expect_eq(mmd_model_validate(&d, err, sizeof err), 0, "%s", err);
    d.create2 = NULL;
    expect_invalid(&d, "function pointer create is NULL");
    mmd_plugin_close(&f.pl);
}

/* Full instances of the plugins of each way to create: create2 alone
 * (ABI 1.2, create NULL), and an ABI 1.1 plugin whose bytes past
 * struct_size hold a create2 that fails. */
static void instance_of(const char *file, uint32_t minor)
{
    static const char *const host_sections[] = {"scenario", NULL};
    struct mmd_settings none = {0};
    struct mmd_plugin pl;
    struct mmd_instance mi;
    int code;

    open_ok(&pl, file);
    cr_expect_eq(pl.model->abi_minor, minor);
    cr_assert_eq(mmd_instance_create(&mi, &pl, &none, host_sections, &code,
                                     err, sizeof err), 0, "%s: %s", file, err);
    cr_expect_float_eq(mi.k.mass, 1000, 1e-12);
    mmd_instance_destroy(&mi);
    mmd_plugin_close(&pl);
}

Test(loader, plugin_with_create2_only)
{
    struct mmd_plugin pl;

    instance_of(TP "create2_only.so", MMD_ABI_VERSION_MINOR);
    open_ok(&pl, TP "create2_only.so");
    cr_expect_null(pl.model->create);
    cr_expect_not_null(MMD_MODEL_FIELD(pl.model, create2));
    mmd_plugin_close(&pl);
}

Test(loader, abi_1_1_plugin_creates_with_create)
{
    instance_of(TP "abi_1_1.so", 1);
}

Test(validate, function_pointers)
{
    static const char *const name[] = {
        "create", "destroy", "set_param", "get_param", "setup",
        "get_constants", "initial_state", "derivatives", "outputs"};
    struct fixture f;
    char phrase[64];

    fixture_open(&f);
    for (int k = 0; k < 9; k++) {
        struct mmd_model d = f.d;
        switch (k) {
        case 0: d.create = NULL; break;
        case 1: d.destroy = NULL; break;
        case 2: d.set_param = NULL; break;
        case 3: d.get_param = NULL; break;
        case 4: d.setup = NULL; break;
        case 5: d.get_constants = NULL; break;
        case 6: d.initial_state = NULL; break;
        case 7: d.derivatives = NULL; break;
        default: d.outputs = NULL; break;
        }
        snprintf(phrase, sizeof phrase, "function pointer %s is NULL",
                 name[k]);
        expect_invalid(&d, phrase);
    }
    mmd_plugin_close(&f.pl);
}

Test(validate, states_and_outputs)
{
    struct fixture f;

    fixture_open(&f);
    f.states[1].name = "Vy";
    expect_invalid(&f.d, "states[1].name 'Vy' does not match");
    f.states[1].name = "1vy";
    expect_invalid(&f.d, "states[1].name '1vy' does not match");
    f.states[1].name = "vy";
    f.states[2].nominal = NAN;
    expect_invalid(&f.d, "states[2] 'r': nominal = nan");
    f.states[2].nominal = INFINITY;
    expect_invalid(&f.d, "states[2] 'r': nominal = inf");
    f.states[2].nominal = -1;
    expect_invalid(&f.d, "states[2] 'r': nominal = -1");
    f.states[2].nominal = 0.5;
    f.states[0].unit = NULL;
    expect_invalid(&f.d, "states[0] 'vx': unit is NULL");
    f.states[0].unit = "m/s";

    f.outs[1].name = "alpha_front";
    expect_invalid(&f.d, "extra_outputs[1].name 'alpha_front' duplicates "
                         "extra_outputs[0]");
    f.outs[1].name = "alpha_rear";
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++) {
        char phrase[96];
        f.outs[0].name = mmd_std_output_names[k];
        snprintf(phrase, sizeof phrase,
                 "extra_outputs[0].name '%s' clashes with the standard",
                 mmd_std_output_names[k]);
        expect_invalid(&f.d, phrase);
    }
    f.outs[0].name = "alpha_front";
    f.outs[0].nominal = 0;
    expect_invalid(&f.d, "extra_outputs[0] 'alpha_front': nominal = 0");
    f.outs[0].nominal = 0.05;
    cr_expect_eq(mmd_model_validate(&f.d, err, sizeof err), 0, "%s", err);
    mmd_plugin_close(&f.pl);
}

Test(validate, parameters)
{
    struct fixture f;
    struct mmd_param *p;

    fixture_open(&f);
    p = &f.params[3];
    p->name = f.params[1].name;
    expect_invalid(&f.d, "params[3].name 'vehicle.wheelbase' duplicates "
                         "params[1]");
    p->name = "Vehicle.Yaw";
    expect_invalid(&f.d, "params[3].name 'Vehicle.Yaw' does not match");
    p->name = "";
    expect_invalid(&f.d, "params[3].name is empty");
    p->name = "vehicle.yaw_inertia";

    p->default_value = "lots";
    expect_invalid(&f.d, "params[3] 'vehicle.yaw_inertia': default_value "
                         "'lots' is not a number");
    p->default_value = "2901 kg";
    expect_invalid(&f.d, "'2901 kg' is not a number");
    p->default_value = "0.5";
    expect_invalid(&f.d, "default_value 0.5 is outside its range [1, 1e+06]");
    p->default_value = "2901";
    p->min = 10, p->max = 5;
    expect_invalid(&f.d, "params[3] 'vehicle.yaw_inertia': range [10, 5] is "
                         "empty");
    p->min = NAN;
    expect_invalid(&f.d, "range [nan, 5] is empty");
    p->min = 1, p->max = 1e6;
    p->doc = NULL;
    expect_invalid(&f.d, "params[3] 'vehicle.yaw_inertia': doc is NULL");
    p->doc = "";
    p->kind = 7;
    expect_invalid(&f.d, "params[3] 'vehicle.yaw_inertia': unknown kind 7");

    p->kind = MMD_PARAM_CHOICE;
    p->choices = "linear|pacejka89|mf";
    p->default_value = "pacejka";
    expect_invalid(&f.d, "default_value 'pacejka' is not one of its choices "
                         "linear|pacejka89|mf");
    p->choices = "linear||mf";
    expect_invalid(&f.d, "choices 'linear||mf' must be non-empty words");
    p->choices = NULL;
    expect_invalid(&f.d, "choices '(NULL)' must be");
    p->choices = "linear|pacejka89|mf";
    p->default_value = "mf";
    cr_expect_eq(mmd_model_validate(&f.d, err, sizeof err), 0, "%s", err);

    /* A path needs no range; its default need not exist at load time. */
    p->kind = MMD_PARAM_PATH;
    p->default_value = "tires/none.tir";
    cr_expect_eq(mmd_model_validate(&f.d, err, sizeof err), 0, "%s", err);
    mmd_plugin_close(&f.pl);
}

/* Every name the host writes into mmd.csv, and every column it becomes
 * with its unit, is refused for an extra output; a parameter in any host
 * section too. */
Test(validate, reserved_names)
{
    static const struct {
        const char *name, *unit, *phrase;
    } bad[] = {
        {"beta", "rad", "'beta' is reserved: the host writes 'beta_deg'"},
        {"beta", "", "'beta' is reserved: the host writes 'beta_deg'"},
        {"status", "", "the host writes 'status'"},
        {"converged", "", "the host writes 'converged'"},
        {"cn", "", "the host writes 'cn'"},
        {"delta", "rad", "the host writes 'delta_deg'"},
        {"mz_ext", "N.m", "the host writes 'mz_ext_N_m'"},
        {"sim_time", "s", "the host writes 'sim_time_s'"},
        {"rhs_evals", "", "the host writes 'rhs_evals'"},
        {"handwheel", "rad", "'handwheel_deg'"},
    };
    static const char *const sections[] = {"scenario", "grid", "controller",
                                           "maneuver", "driver", "course"};
    struct fixture f;
    char phrase[128];

    fixture_open(&f);
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        f.outs[1].name = bad[i].name;
        f.outs[1].unit = bad[i].unit;
        expect_invalid(&f.d, bad[i].phrase);
    }
    /* two outputs that become one column */
    f.outs[1].name = "alpha_front";
    f.outs[1].unit = "rad";
    f.outs[0].name = "alpha_front_deg";
    f.outs[0].unit = "";
    expect_invalid(&f.d, "both become mmd.csv column 'alpha_front_deg'");
    f.outs[0].name = "alpha_rear";
    f.outs[0].unit = "rad";
    /* a name that merely starts like a host column is fine */
    f.outs[1].name = "beta_front";
    cr_expect_eq(mmd_model_validate(&f.d, err, sizeof err), 0, "%s", err);
    for (size_t i = 0; i < sizeof sections / sizeof *sections; i++) {
        char name[64];
        snprintf(name, sizeof name, "%s.gain", sections[i]);
        f.params[10].name = name;
        snprintf(phrase, sizeof phrase, "'%s' is in the host's [%s] section",
                 name, sections[i]);
        expect_invalid(&f.d, phrase);
    }
    f.params[10].name = "controllers.gain"; /* not a host section */
    cr_expect_eq(mmd_model_validate(&f.d, err, sizeof err), 0, "%s", err);
    mmd_plugin_close(&f.pl);
}

/* A short err buffer still gets a terminated, truncated message. */
Test(validate, short_error_buffer)
{
    struct fixture f;
    char small[12];

    fixture_open(&f);
    f.states[0].nominal = 0;
    memset(small, 'x', sizeof small);
    cr_expect_eq(mmd_model_validate(&f.d, small, sizeof small), -1);
    cr_expect_lt(strlen(small), sizeof small);
    mmd_plugin_close(&f.pl);
}

/* ------------------------------------------------------------------ */
/* Standard outputs, info, exports */

Test(loader, standard_output_names_and_units)
{
    static const char *const names[] = {"vx", "vy", "r", "ax", "ay",
                                        "mz_tire", "fy_front", "fy_rear",
                                        "roll"};
    static const char *const units[] = {"m/s", "m/s", "rad/s", "m/s2", "m/s2",
                                        "N.m", "N", "N", "rad"};

    cr_assert_eq(MMD_NUM_STD_OUTPUTS, 9);
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++) {
        cr_expect_str_eq(mmd_std_output_names[k], names[k]);
        cr_expect_str_eq(mmd_std_output_units[k], units[k]);
    }
}

/* The line of `text` that contains `key`, copied into line. */
static int line_with(const char *text, const char *key, char *line,
                     size_t len)
{
    const char *p = strstr(text, key), *start, *end;

    if (!p)
        return 0;
    for (start = p; start > text && start[-1] != '\n'; start--)
        ;
    end = strchr(p, '\n');
    snprintf(line, len, "%.*s", (int)(end ? end - start : (long)strlen(start)),
             start);
    return 1;
}

static char *info_text(const char *spec)
{
    struct mmd_plugin pl;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);

    cr_assert_not_null(f);
    open_ok(&pl, spec);
    mmd_plugin_print_info(&pl, f);
    fclose(f);
    mmd_plugin_close(&pl);
    return buf;
}

Test(loader, print_info_shows_the_descriptor)
{
    char *s = info_text(TP "good.so");
    char line[512];
    const char *want[] = {"good", "org.mmd.test.good", "version 1.0",
                          "ABI          1.", "good.so", "Linear bicycle",
                          "states (3)", "parameters (11)", "extra outputs (2)",
                          "standard outputs (9)", "alpha_rear", "fy_front",
                          "N.m", "kg.m2", "yaw rate"};

    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++)
        cr_expect(strstr(s, want[i]), "no '%s' in:\n%s", want[i], s);
    cr_assert(line_with(s, "vehicle.mass ", line, sizeof line));
    cr_expect(strstr(line, "kg") && strstr(line, "1707") &&
                  strstr(line, "[1, 100000]") && strstr(line, "total mass"),
              "%s", line);
    cr_expect(!strstr(line, "UNUSED"), "%s", line);
    cr_assert(line_with(s, "suspension.roll_stiffness", line, sizeof line));
    cr_expect(strstr(line, "UNUSED") && strstr(line, "N.m/rad"), "%s", line);
    cr_assert(line_with(s, "steering.ratio", line, sizeof line));
    cr_expect(strstr(line, " - "), "a dimensionless unit shows as '-': %s",
              line);
    free(s);

    s = info_text(TP "two_models.so:1");
    cr_expect(strstr(s, "lag_slow"), "%s", s);
    cr_expect(strstr(s, "index        1 of 2"), "%s", s);
    cr_assert(line_with(s, "tire.model", line, sizeof line), "%s", s);
    cr_expect(strstr(line, "linear|pacejka89|mf") && strstr(line, "UNUSED"),
              "%s", line);
    cr_expect(strstr(s, "extra outputs (0):\n  (none)"), "%s", s);
    free(s);
}

/* The names `nm -D --defined-only` lists for file, space-separated. */
static void exported(const char *file, char *names, size_t len)
{
    char cmd[PATH_MAX + 64], line[512], sym[256];
    size_t used = 0;
    FILE *p;

    snprintf(cmd, sizeof cmd, "nm -D --defined-only '%s'", file);
    p = popen(cmd, "r");
    cr_assert_not_null(p);
    names[0] = '\0';
    while (fgets(line, sizeof line, p))
        if (sscanf(line, "%*s %*s %255s", sym) == 1 && used < len) {
            int n = snprintf(names + used, len - used, "%s%s",
                             used ? " " : "", sym);
            used += n > 0 ? (size_t)n : 0;
        }
    cr_assert_eq(pclose(p), 0, "nm failed on %s", file);
}

Test(loader, test_plugins_export_only_the_entry)
{
    char names[4096];

    exported(TP "good.so", names, sizeof names);
    cr_expect_str_eq(names, "mmd_model_get");
    exported(TP "two_models.so", names, sizeof names);
    cr_expect_str_eq(names, "mmd_model_get");
}

/* Requires the shipped plugins to be built: every .so in BUILD/plugins
 * (bicycle3dof.so at least) loads, validates and exports only
 * mmd_model_get. */
Test(loader, shipped_plugins_export_only_the_entry)
{
    const char *dir = BUILD_DIR "/plugins";
    char file[PATH_MAX], names[4096];
    struct mmd_plugin pl;
    struct dirent *e;
    DIR *d;
    int found = 0;

    cr_assert_eq(access(BUILD_DIR "/plugins/bicycle3dof.so", R_OK), 0,
                 "%s/plugins/bicycle3dof.so is not built", BUILD_DIR);
    d = opendir(dir);
    cr_assert_not_null(d);
    while ((e = readdir(d)))
        if (ends_with(e->d_name, ".so")) {
            snprintf(file, sizeof file, "%s/%s", dir, e->d_name);
            exported(file, names, sizeof names);
            cr_expect_str_eq(names, "mmd_model_get", "%s exports: %s", file,
                             names);
            open_ok(&pl, file);
            mmd_plugin_close(&pl);
            found++;
        }
    closedir(d);
    cr_expect_geq(found, 1);
}

/* ------------------------------------------------------------------ */
/* The CLI */

/* Run a shell command; its output (both streams) into out. Returns the
 * exit status. */
static int run(const char *cmd, char *out, size_t len)
{
    int st;

    cr_assert_eq(access(MMD, X_OK), 0, "%s is not built", MMD);
    st = cli_pipe(cmd, 1, out, len);
    cr_assert(st >= 0, "%s did not exit normally", cmd);
    return st;
}

Test(cli, info_good)
{
    static char out[65536];

    cr_expect_eq(run(MMD " plugin info " TP "good.so", out, sizeof out), 0,
                 "%s", out);
    cr_expect(strstr(out, "org.mmd.test.good"), "%s", out);
    cr_expect(strstr(out, "vehicle.cg_to_front"), "%s", out);
    cr_expect(strstr(out, "UNUSED"), "%s", out);
}

Test(cli, info_broken_exits_3)
{
    static char out[65536];

    cr_expect_eq(run(MMD " plugin info " TP "bad_nominal.so", out,
                     sizeof out),
                 3, "%s", out);
    cr_expect(strstr(out, "error") && strstr(out, "bad_nominal.so") &&
                  strstr(out, "nominal = 0"),
              "%s", out);
    cr_expect_eq(run(MMD " plugin info " TP "good.so:1", out, sizeof out), 3,
                 "%s", out);
    cr_expect(strstr(out, "no model at index 1"), "%s", out);
}

Test(cli, usage_errors_exit_1)
{
    static char out[65536];

    cr_expect_eq(run(MMD " plugin", out, sizeof out), 1, "%s", out);
    cr_expect(strstr(out, "usage: mmd plugin"), "%s", out);
    cr_expect_eq(run(MMD " plugin info", out, sizeof out), 1, "%s", out);
    cr_expect_eq(run(MMD " plugin frobnicate x", out, sizeof out), 1, "%s",
                 out);
    cr_expect_eq(run(MMD " plugin --help", out, sizeof out), 0, "%s", out);
    cr_expect(strstr(out, "MMD_PLUGIN_PATH"), "%s", out);
}

Test(cli, list_shows_models_and_reports_broken_files)
{
    static char out[65536];
    char line[512];

    cr_expect_eq(run("MMD_PLUGIN_PATH=" TP " " MMD " plugin list", out,
                     sizeof out),
                 0, "%s", out);
    cr_assert(line_with(out, "lag_slow", line, sizeof line), "%s", out);
    cr_expect(strstr(line, "org.mmd.test.lag-slow") &&
                  strstr(line, "two_models.so:1"),
              "%s", line);
    cr_assert(line_with(out, "org.mmd.test.good", line, sizeof line), "%s",
              out);
    cr_expect(strstr(line, "good.so"), "%s", line);
    cr_expect(strstr(out, "warning") && strstr(out, "bad_default.so"), "%s",
              out);
}

static int poison_param_inert(void *inst, const char *name, char *why,
                              size_t whylen)
{
    (void)inst; (void)name;
    snprintf(why, whylen, "poison param_inert");
    return 1;
}

/* A 1.2 descriptor ends before param_inert (ABI 1.3): the host never
 * asks it, so every parameter counts as having an effect; a 1.3 one is
 * asked. */
Test(validate, param_inert_read_only_when_covered)
{
    struct fixture f;
    struct mmd_model d;
    char why[64] = "";

    fixture_open(&f);
    d = f.d;
    d.abi_minor = 2;
    d.param_inert = poison_param_inert;
    d.struct_size = (uint32_t)offsetof(struct mmd_model, param_inert);
    cr_expect_eq(mmd_model_validate(&d, err, sizeof err), 0, "%s", err);
    cr_expect_eq(mmd_model_param_inert(&d, NULL, "x", why, sizeof why), 0);
    cr_expect_str_empty(why);
    d.struct_size = (uint32_t)sizeof d;
    cr_expect_eq(mmd_model_param_inert(&d, NULL, "x", why, sizeof why), 1);
    cr_expect_str_eq(why, "poison param_inert");
    mmd_plugin_close(&f.pl);
}
