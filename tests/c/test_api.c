/* Exercises every libd3po function and error path from C. Driven by
 * tests/c_api.rs, which writes the model and the expected actions (computed
 * with d3po-infer's Rust API, not by this program).
 *
 * usage: test_api MODEL CASES SERVICE VERSION
 * CASES: "dims OBS PREF ACT", then three cases, each three lines of floats
 * (preference, observation, expected action): case 0 under the default
 * (uniform) preference, case 1 under a preference set locally, case 2 under
 * one published over the preference channel. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "d3po.h"

static int failures = 0;

#define CHECK(cond)                                                          \
    do {                                                                     \
        if (!(cond)) {                                                       \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, \
                    #cond);                                                  \
            failures++;                                                      \
        }                                                                    \
    } while (0)

#define CHECK_RC(call, want)                                                 \
    do {                                                                     \
        d3po_result rc_ = (call);                                            \
        if (rc_ != (want)) {                                                 \
            fprintf(stderr, "%s:%d: %s returned %d (%s), want %s\n",         \
                    __FILE__, __LINE__, #call, (int)rc_,                     \
                    d3po_strerror((int)rc_), #want);                         \
            failures++;                                                      \
        }                                                                    \
    } while (0)

enum { MAX_DIM = 512 };

typedef struct {
    float pref[MAX_DIM], obs[MAX_DIM], action[MAX_DIM];
} test_case;

static size_t obs_dim, pref_dim, act_len;
static test_case cases[3];

static int read_floats(FILE *f, float *out, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (fscanf(f, "%f", &out[i]) != 1) return -1;
    return 0;
}

static int read_cases(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    int ok = fscanf(f, " dims %zu %zu %zu", &obs_dim, &pref_dim, &act_len) == 3 &&
             obs_dim <= MAX_DIM && pref_dim <= MAX_DIM && act_len <= MAX_DIM;
    for (int c = 0; ok && c < 3; c++)
        ok = read_floats(f, cases[c].pref, pref_dim) == 0 &&
             read_floats(f, cases[c].obs, obs_dim) == 0 &&
             read_floats(f, cases[c].action, act_len) == 0;
    fclose(f);
    return ok ? 0 : -1;
}

static unsigned char *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc((size_t)n);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return buf;
}

/* The action equals the expected one (same f32 arithmetic, so a tight tolerance). */
static void check_action(const float *got, const float *want, const char *what) {
    for (size_t i = 0; i < act_len; i++) {
        if (fabsf(got[i] - want[i]) > 1e-5f * (1.0f + fabsf(want[i]))) {
            fprintf(stderr, "%s: action[%zu] = %.9g, expected %.9g\n", what, i,
                    (double)got[i], (double)want[i]);
            failures++;
            return;
        }
    }
}

static void check_pref_is(const d3po_policy *p, const float *want) {
    float got[MAX_DIM];
    CHECK_RC(d3po_policy_get_preference(p, got, pref_dim), D3PO_OK);
    for (size_t i = 0; i < pref_dim; i++) CHECK(fabsf(got[i] - want[i]) < 1e-6f);
}

static void test_load_errors(const unsigned char *bytes, size_t len) {
    d3po_policy *p = (d3po_policy *)0x1; /* sentinel: must stay untouched on error */
    d3po_policy *const sentinel = p;
    CHECK_RC(d3po_policy_load(NULL, len, &p), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_load(bytes, len, NULL), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_load(bytes, 0, &p), D3PO_MODEL_INVALID);
    CHECK_RC(d3po_policy_load(bytes, len / 2, &p), D3PO_MODEL_INVALID);
    unsigned char *corrupt = malloc(len);
    memcpy(corrupt, bytes, len);
    corrupt[len / 2] ^= 0x10;
    CHECK_RC(d3po_policy_load(corrupt, len, &p), D3PO_MODEL_CHECKSUM);
    /* Misaligned copy of a valid model: still loads (weights are copied). */
    unsigned char *shifted = malloc(len + 1);
    memcpy(shifted + 1, bytes, len);
    d3po_policy *q = NULL;
    CHECK_RC(d3po_policy_load(shifted + 1, len, &q), D3PO_OK);
    CHECK(q != NULL);
    d3po_policy_free(q);
    free(shifted);
    free(corrupt);
    CHECK_RC(d3po_policy_load_path(NULL, &p), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_load_path("/nonexistent/model.d3po", &p), D3PO_IO);
    /* No size to check: read up to one byte past the format's limit, then refused. */
    CHECK_RC(d3po_policy_load_path("/dev/zero", &p), D3PO_MODEL_TOO_LARGE);
    CHECK_RC(d3po_policy_load_path("\xff\xfe.d3po", &p), D3PO_INVALID_UTF8);
    CHECK(p == sentinel);
}

static void test_policy(const char *model_path, const unsigned char *bytes, size_t len) {
    d3po_policy *p = NULL;
    CHECK_RC(d3po_policy_load_path(model_path, &p), D3PO_OK);
    if (!p) return;
    d3po_policy *from_bytes = NULL;
    CHECK_RC(d3po_policy_load(bytes, len, &from_bytes), D3PO_OK);

    size_t n = 0;
    CHECK_RC(d3po_policy_obs_dim(p, &n), D3PO_OK);
    CHECK(n == obs_dim);
    CHECK_RC(d3po_policy_pref_dim(p, &n), D3PO_OK);
    CHECK(n == pref_dim);
    CHECK_RC(d3po_policy_action_len(p, &n), D3PO_OK);
    CHECK(n == act_len);
    CHECK_RC(d3po_policy_obs_dim(NULL, &n), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_pref_dim(p, NULL), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_action_len(NULL, NULL), D3PO_NULL_POINTER);

    /* Case 0: the default preference is uniform. */
    check_pref_is(p, cases[0].pref);
    uint64_t seq = 99;
    CHECK_RC(d3po_policy_preference_seq(p, &seq), D3PO_OK);
    CHECK(seq == 0);
    float out[MAX_DIM];
    CHECK_RC(d3po_policy_act(p, cases[0].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[0].action, "case 0 (uniform)");
    CHECK_RC(d3po_policy_act(from_bytes, cases[0].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[0].action, "case 0 (loaded from bytes)");

    /* Case 1: a locally set preference. */
    CHECK_RC(d3po_policy_set_preference(p, cases[1].pref, pref_dim), D3PO_OK);
    CHECK_RC(d3po_policy_act(p, cases[1].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[1].action, "case 1 (set locally)");

    /* act errors leave `out` untouched. */
    float untouched[MAX_DIM];
    for (size_t i = 0; i < act_len; i++) untouched[i] = out[i] = -12345.0f;
    CHECK_RC(d3po_policy_act(NULL, cases[1].obs, obs_dim, out, act_len), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_act(p, NULL, obs_dim, out, act_len), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_act(p, cases[1].obs, obs_dim, NULL, act_len), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_act(p, cases[1].obs, obs_dim - 1, out, act_len), D3PO_OBS_LENGTH);
    CHECK_RC(d3po_policy_act(p, cases[1].obs, obs_dim, out, act_len - 1), D3PO_OUTPUT_LENGTH);
    CHECK_RC(d3po_policy_act(p, cases[1].obs, obs_dim, out, act_len + 1), D3PO_OUTPUT_LENGTH);
    float bad_obs[MAX_DIM];
    memcpy(bad_obs, cases[1].obs, obs_dim * sizeof(float));
    bad_obs[obs_dim - 1] = NAN;
    CHECK_RC(d3po_policy_act(p, bad_obs, obs_dim, out, act_len), D3PO_OBS_NON_FINITE);
    bad_obs[obs_dim - 1] = INFINITY;
    CHECK_RC(d3po_policy_act(p, bad_obs, obs_dim, out, act_len), D3PO_OBS_NON_FINITE);
    CHECK(memcmp(out, untouched, act_len * sizeof(float)) == 0);
    /* A misaligned float pointer is refused, not dereferenced. */
    CHECK_RC(d3po_policy_act(p, (const float *)((const char *)cases[1].obs + 1), obs_dim, out,
                             act_len),
             D3PO_MISALIGNED);

    /* Bad preferences: an error code, and the previous preference stays. */
    float bad[MAX_DIM];
    memcpy(bad, cases[1].pref, pref_dim * sizeof(float));
    bad[0] = NAN;
    CHECK_RC(d3po_policy_set_preference(p, bad, pref_dim), D3PO_PREF_NON_FINITE);
    bad[0] = -0.5f;
    CHECK_RC(d3po_policy_set_preference(p, bad, pref_dim), D3PO_PREF_NEGATIVE);
    for (size_t i = 0; i < pref_dim; i++) bad[i] = 0.0f;
    CHECK_RC(d3po_policy_set_preference(p, bad, pref_dim), D3PO_PREF_ZERO);
    CHECK_RC(d3po_policy_set_preference(p, cases[1].pref, pref_dim - 1), D3PO_PREF_LENGTH);
    CHECK_RC(d3po_policy_set_preference(p, cases[1].pref, pref_dim + 1), D3PO_PREF_LENGTH);
    CHECK_RC(d3po_policy_set_preference(p, NULL, pref_dim), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_set_preference(NULL, cases[1].pref, pref_dim), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_get_preference(p, out, pref_dim - 1), D3PO_OUTPUT_LENGTH);
    CHECK_RC(d3po_policy_get_preference(p, NULL, pref_dim), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_get_preference(NULL, out, pref_dim), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_preference_seq(NULL, &seq), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_preference_seq(p, NULL), D3PO_NULL_POINTER);
    CHECK_RC(d3po_policy_act(p, cases[1].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[1].action, "case 1 after rejected preferences");

    d3po_policy_free(from_bytes);
    d3po_policy_free(p);
    d3po_policy_free(NULL);
}

static void test_channel(const char *model_path, const char *service) {
    d3po_pref_subscriber *sub = NULL, *sub2 = NULL;
    d3po_pref_publisher *pub = NULL, *pub2 = NULL;
    d3po_policy *p = NULL, *p2 = NULL;
    CHECK_RC(d3po_policy_load_path(model_path, &p), D3PO_OK);
    CHECK_RC(d3po_policy_load_path(model_path, &p2), D3PO_OK);

    CHECK_RC(d3po_pref_subscriber_open(NULL, &sub), D3PO_NULL_POINTER);
    CHECK_RC(d3po_pref_subscriber_open(service, NULL), D3PO_NULL_POINTER);
    CHECK_RC(d3po_pref_subscriber_open("", &sub), D3PO_IPC_SERVICE_NAME);
    CHECK_RC(d3po_pref_subscriber_open("\xff", &sub), D3PO_INVALID_UTF8);
    CHECK_RC(d3po_pref_publisher_open(NULL, &pub), D3PO_NULL_POINTER);
    CHECK_RC(d3po_pref_publisher_open(service, NULL), D3PO_NULL_POINTER);
    CHECK(sub == NULL && pub == NULL);

    /* Two controllers, opened before any publisher exists. */
    CHECK_RC(d3po_pref_subscriber_open(service, &sub), D3PO_OK);
    CHECK_RC(d3po_pref_subscriber_open(service, &sub2), D3PO_OK);
    bool changed = true;
    uint64_t seq = 99;
    CHECK_RC(d3po_pref_poll(sub, p, &changed, &seq), D3PO_OK);
    CHECK(!changed && seq == 0);
    CHECK_RC(d3po_pref_poll(NULL, p, &changed, &seq), D3PO_NULL_POINTER);
    CHECK_RC(d3po_pref_poll(sub, NULL, &changed, &seq), D3PO_NULL_POINTER);
    CHECK_RC(d3po_pref_poll(sub, p, NULL, NULL), D3PO_OK); /* outputs are optional */

    CHECK_RC(d3po_pref_publisher_open(service, &pub), D3PO_OK);
    CHECK_RC(d3po_pref_publisher_open(service, &pub2), D3PO_IPC_PUBLISHER_BUSY);
    CHECK(pub2 == NULL);

    /* Case 2: published, polled, applied; both controllers see it. */
    uint64_t pub_seq = 0;
    CHECK_RC(d3po_pref_publish(pub, cases[2].pref, pref_dim, &pub_seq), D3PO_OK);
    CHECK(pub_seq == 1);
    CHECK_RC(d3po_pref_poll(sub, p, &changed, &seq), D3PO_OK);
    CHECK(changed && seq == pub_seq);
    CHECK_RC(d3po_pref_poll(sub, p, &changed, &seq), D3PO_OK);
    CHECK(!changed && seq == pub_seq);
    CHECK_RC(d3po_pref_poll(sub2, p2, &changed, &seq), D3PO_OK);
    CHECK(changed && seq == pub_seq);
    CHECK_RC(d3po_policy_preference_seq(p, &seq), D3PO_OK);
    CHECK(seq == pub_seq);
    float out[MAX_DIM];
    CHECK_RC(d3po_policy_act(p, cases[2].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[2].action, "case 2 (published)");
    CHECK_RC(d3po_policy_act(p2, cases[2].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[2].action, "case 2 (second controller)");

    /* The publisher refuses invalid preferences without using a number. */
    float bad[MAX_DIM];
    memcpy(bad, cases[1].pref, pref_dim * sizeof(float));
    bad[1] = NAN;
    CHECK_RC(d3po_pref_publish(pub, bad, pref_dim, &pub_seq), D3PO_PREF_NON_FINITE);
    bad[1] = -1.0f;
    CHECK_RC(d3po_pref_publish(pub, bad, pref_dim, &pub_seq), D3PO_PREF_NEGATIVE);
    CHECK_RC(d3po_pref_publish(pub, bad, 0, &pub_seq), D3PO_PREF_LENGTH);
    CHECK_RC(d3po_pref_publish(pub, NULL, pref_dim, &pub_seq), D3PO_NULL_POINTER);
    CHECK_RC(d3po_pref_publish(NULL, cases[1].pref, pref_dim, &pub_seq), D3PO_NULL_POINTER);
    CHECK(pub_seq == 1);

    /* A valid preference of the wrong dimension for this model: the poll
     * reports it once, the previous preference stays in force. */
    CHECK_RC(d3po_pref_publish(pub, cases[1].pref, pref_dim - 1, &pub_seq), D3PO_OK);
    CHECK(pub_seq == 2);
    CHECK_RC(d3po_pref_poll(sub, p, &changed, &seq), D3PO_PREF_LENGTH);
    CHECK_RC(d3po_pref_poll(sub, p, &changed, &seq), D3PO_OK);
    CHECK(!changed && seq == 1);
    CHECK_RC(d3po_policy_act(p, cases[2].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[2].action, "case 2 after a wrong-dimension update");

    /* The publisher goes away; the controller keeps its preference and a new
     * publisher takes over, continuing the sequence. */
    d3po_pref_publisher_free(pub);
    pub = NULL;
    CHECK_RC(d3po_pref_poll(sub, p, &changed, &seq), D3PO_OK);
    CHECK(!changed && seq == 1);
    CHECK_RC(d3po_pref_publisher_open(service, &pub2), D3PO_OK);
    CHECK_RC(d3po_pref_publish(pub2, cases[1].pref, pref_dim, NULL), D3PO_OK);
    CHECK_RC(d3po_pref_poll(sub, p, &changed, &seq), D3PO_OK);
    CHECK(changed && seq == 3);
    CHECK_RC(d3po_policy_act(p, cases[1].obs, obs_dim, out, act_len), D3PO_OK);
    check_action(out, cases[1].action, "case 1 (published by the second publisher)");

    d3po_pref_publisher_free(pub2);
    d3po_pref_publisher_free(NULL);
    d3po_pref_subscriber_free(sub2);
    d3po_pref_subscriber_free(sub);
    d3po_pref_subscriber_free(NULL);
    d3po_policy_free(p2);
    d3po_policy_free(p);
}

static void test_strings(const char *version) {
    CHECK(strcmp(d3po_version(), version) == 0);
    const int codes[] = {D3PO_OK, D3PO_NULL_POINTER, D3PO_MISALIGNED, D3PO_PANIC,
                         D3PO_INTERNAL, D3PO_INVALID_UTF8, D3PO_IO, D3PO_MODEL_INVALID,
                         D3PO_MODEL_VERSION, D3PO_MODEL_CHECKSUM, D3PO_MODEL_TOO_LARGE,
                         D3PO_OBS_LENGTH, D3PO_OBS_NON_FINITE, D3PO_OUTPUT_LENGTH,
                         D3PO_NON_FINITE_OUTPUT,
                         D3PO_PREF_LENGTH, D3PO_PREF_NON_FINITE, D3PO_PREF_NEGATIVE,
                         D3PO_PREF_ZERO, D3PO_IPC_SERVICE_NAME, D3PO_IPC_UNAVAILABLE,
                         D3PO_IPC_INCOMPATIBLE, D3PO_IPC_PUBLISHER_BUSY, D3PO_IPC_SLOT_HELD};
    const char *unknown = d3po_strerror(-1);
    CHECK(unknown != NULL && strstr(unknown, "unknown") != NULL);
    CHECK(d3po_strerror(9999) == unknown);
    for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++) {
        const char *m = d3po_strerror(codes[i]);
        CHECK(m != NULL && m[0] != '\0' && m != unknown);
        for (size_t j = 0; j < i; j++) CHECK(strcmp(m, d3po_strerror(codes[j])) != 0);
    }
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s MODEL CASES SERVICE VERSION\n", argv[0]);
        return 2;
    }
    if (read_cases(argv[2]) != 0) {
        fprintf(stderr, "cannot read cases from %s\n", argv[2]);
        return 2;
    }
    size_t len = 0;
    unsigned char *bytes = read_file(argv[1], &len);
    if (!bytes) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    test_strings(argv[4]);
    test_load_errors(bytes, len);
    test_policy(argv[1], bytes, len);
    test_channel(argv[1], argv[3]);
    free(bytes);
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("all C API checks passed\n");
    return 0;
}
