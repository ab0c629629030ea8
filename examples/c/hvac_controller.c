/* An HVAC controller for the building-9d simulation, in C, on libd3po.
 *
 * usage: hvac_controller MODEL SERVICE
 *
 * Reads one observation per line on stdin (as written by the building_sim
 * example), writes one action line to stdout, and logs to stderr. Every tick
 * it polls the preference service SERVICE: when an operator publishes a new
 * trade-off (`d3po-train pref set --service SERVICE w1,…,w9`) the next action
 * uses it — no restart, no lock, no syscall on the tick.
 *
 * Run: see examples/c/Makefile (`make run`). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "d3po.h"

enum { MAX_DIM = 512, LINE = 16384 };

static int fail(const char *what, d3po_result rc) {
    fprintf(stderr, "hvac_controller: %s: %s\n", what, d3po_strerror((int)rc));
    return 1;
}

/* Parses exactly n floats from a line; returns 0 on success. */
static int parse_floats(char *line, float *out, size_t n) {
    char *p = line;
    for (size_t i = 0; i < n; i++) {
        char *end = NULL;
        out[i] = strtof(p, &end);
        if (end == p) return -1;
        p = end;
    }
    return 0;
}

static float mean(const float *v, size_t n) {
    double s = 0.0;
    for (size_t i = 0; i < n; i++) s += v[i];
    return (float)(s / (double)n);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s MODEL SERVICE\n", argv[0]);
        return 2;
    }
    d3po_policy *policy = NULL;
    d3po_result rc = d3po_policy_load_path(argv[1], &policy);
    if (rc != D3PO_OK) return fail(argv[1], rc);
    size_t obs_dim = 0, pref_dim = 0, act_len = 0;
    d3po_policy_obs_dim(policy, &obs_dim);
    d3po_policy_pref_dim(policy, &pref_dim);
    d3po_policy_action_len(policy, &act_len);
    if (obs_dim > MAX_DIM || act_len > MAX_DIM) return fail("model too large", D3PO_OBS_LENGTH);

    d3po_pref_subscriber *sub = NULL;
    rc = d3po_pref_subscriber_open(argv[2], &sub);
    if (rc != D3PO_OK) return fail(argv[2], rc);
    fprintf(stderr, "hvac_controller (libd3po %s): %zu obs, %zu objectives, %zu actions; "
            "preferences from service '%s'\n", d3po_version(), obs_dim, pref_dim, act_len,
            argv[2]);

    static char line[LINE];
    float obs[MAX_DIM], action[MAX_DIM], pref[MAX_DIM];
    unsigned long tick = 0;
    while (fgets(line, sizeof line, stdin)) {
        if (parse_floats(line, obs, obs_dim) != 0) {
            fprintf(stderr, "hvac_controller: tick %lu: bad observation line\n", tick);
            break;
        }
        /* The hot path: one poll (an atomic load when nothing changed), one act. */
        bool changed = false;
        uint64_t seq = 0;
        rc = d3po_pref_poll(sub, policy, &changed, &seq);
        if (rc != D3PO_OK) {
            /* Invalid or wrong-dimension update: keep the previous ω. */
            fprintf(stderr, "tick %lu: preference update rejected (%s); keeping the previous one\n",
                    tick, d3po_strerror((int)rc));
        }
        rc = d3po_policy_act(policy, obs, obs_dim, action, act_len);
        if (rc != D3PO_OK) {
            fail("act", rc);
            break;
        }
        if (changed) {
            d3po_policy_get_preference(policy, pref, pref_dim);
            fprintf(stderr, "tick %lu: applied preference update %llu: [", tick,
                    (unsigned long long)seq);
            for (size_t i = 0; i < pref_dim; i++)
                fprintf(stderr, "%s%.3f", i ? ", " : "", (double)pref[i]);
            fprintf(stderr, "] -> mean action %.4f\n", (double)mean(action, act_len));
        } else if (tick % 50 == 0) {
            fprintf(stderr, "tick %lu: mean action %.4f (update %llu)\n", tick,
                    (double)mean(action, act_len), (unsigned long long)seq);
        }
        for (size_t i = 0; i < act_len; i++) printf("%s%.9g", i ? " " : "", (double)action[i]);
        printf("\n");
        fflush(stdout);
        tick++;
    }
    d3po_pref_subscriber_free(sub);
    d3po_policy_free(policy);
    fprintf(stderr, "hvac_controller: %lu ticks\n", tick);
    return 0;
}
