/* watch_swarm: a program outside swarmtrack that watches a running swarm over Cyclone DDS, built
 * from the IDL files swarmtrack installs and nothing else of ours. Per step it pairs the world's
 * ground truth with every vehicle's target estimate of that step and prints the estimation error.
 *
 *   CYCLONEDDS_URI=file://$PWD/cyclonedds.xml ./watch_swarm --domain 7 --prefix demo/ --vehicles 5
 *
 * Exit status: 0 after --steps steps had the truth and a valid estimate of every vehicle, 1 when
 * --timeout seconds passed first, 2 for a bad command line or a DDS error. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "swarmtrack/msg/Estimation.h"
#include "swarmtrack/msg/System.h"

enum { kWindow = 512, kMaxVehicles = 64, kBatch = 16 };

typedef struct {
  uint64_t step; /* UINT64_MAX: slot empty */
  double target[2];
  double estimate[kMaxVehicles][2]; /* NaN: no valid estimate of this vehicle yet */
  int complete;
} StepSlot;

static StepSlot slots[kWindow];

static StepSlot* SlotOf(uint64_t step) {
  StepSlot* s = &slots[step % kWindow];
  if (s->step != step) {
    s->step = step;
    s->target[0] = s->target[1] = NAN;
    for (int i = 0; i < kMaxVehicles; ++i) s->estimate[i][0] = s->estimate[i][1] = NAN;
    s->complete = 0;
  }
  return s;
}

/* Once a step has the truth and every vehicle's estimate: prints its errors and adds them up. */
static void Complete(StepSlot* s, long vehicles, double* sum_error, long* done) {
  if (s->complete || !isfinite(s->target[0])) return;
  for (long v = 0; v < vehicles; ++v) {
    if (!isfinite(s->estimate[v][0])) return;
  }
  s->complete = 1;
  ++*done;
  printf("step %llu target (%.2f, %.2f) m, error", (unsigned long long)s->step, s->target[0], s->target[1]);
  for (long v = 0; v < vehicles; ++v) {
    const double e = hypot(s->estimate[v][0] - s->target[0], s->estimate[v][1] - s->target[1]);
    sum_error[v] += e;
    printf(" v%ld %.3f", v, e);
  }
  printf(" m\n");
  fflush(stdout);
}

static int Usage(const char* why) {
  fprintf(stderr, "watch_swarm: %s\nusage: watch_swarm --domain D --prefix P --vehicles N [--steps K] [--timeout S]\n",
          why);
  return 2;
}

static int ParsePositive(const char* text, long max, long* out) {
  char* end = NULL;
  const long v = strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < 0 || v > max) return 0;
  *out = v;
  return 1;
}

int main(int argc, char** argv) {
  long domain = -1, vehicles = 0, steps = 100, timeout_s = 60;
  const char* prefix = "";
  for (int i = 1; i < argc; ++i) {
    const char* opt = argv[i];
    if (strcmp(opt, "--help") == 0) {
      printf("usage: watch_swarm --domain D --prefix P --vehicles N [--steps K] [--timeout S]\n");
      return 0;
    }
    if (i + 1 >= argc) return Usage("an option's value is missing");
    const char* val = argv[++i];
    if (strcmp(opt, "--domain") == 0) {
      if (!ParsePositive(val, 232, &domain)) return Usage("--domain: must be 0..232");
    } else if (strcmp(opt, "--prefix") == 0) {
      prefix = val;
    } else if (strcmp(opt, "--vehicles") == 0) {
      if (!ParsePositive(val, kMaxVehicles, &vehicles) || vehicles == 0) return Usage("--vehicles: must be 1..64");
    } else if (strcmp(opt, "--steps") == 0) {
      if (!ParsePositive(val, 1000000, &steps) || steps == 0) return Usage("--steps: must be 1..1000000");
    } else if (strcmp(opt, "--timeout") == 0) {
      if (!ParsePositive(val, 86400, &timeout_s) || timeout_s == 0) return Usage("--timeout: must be 1..86400 s");
    } else {
      return Usage("unknown option");
    }
  }
  if (domain < 0 || vehicles == 0) return Usage("--domain and --vehicles are required");
  for (int i = 0; i < kWindow; ++i) slots[i].step = UINT64_MAX;

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "watch_swarm: dds_create_participant: %s\n", dds_strretcode(participant));
    return 2;
  }
  /* Reliable with some depth: swarmtrack writes these reliable, and a reader that is briefly slow
   * must not lose steps (a best-effort reader would match too). */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);

  char name[256];
  snprintf(name, sizeof name, "%sswarmtrack/ground_truth", prefix);
  const dds_entity_t truth_topic = dds_create_topic(participant, &swarmtrack_msg_GroundTruth_desc, name, NULL, NULL);
  dds_entity_t readers[1 + kMaxVehicles];
  readers[0] = dds_create_reader(participant, truth_topic, qos, NULL);
  for (long v = 0; v < vehicles; ++v) {
    /* Each vehicle's estimates go on a topic of their own (swarmtrack/target_estimate/v<N>). */
    snprintf(name, sizeof name, "%sswarmtrack/target_estimate/v%ld", prefix, v);
    const dds_entity_t t = dds_create_topic(participant, &swarmtrack_msg_TargetEstimate_desc, name, NULL, NULL);
    readers[1 + v] = t < 0 ? t : dds_create_reader(participant, t, qos, NULL);
  }
  dds_delete_qos(qos);
  const dds_entity_t waitset = dds_create_waitset(participant);
  for (long r = 0; r <= vehicles; ++r) {
    if (readers[r] < 0) {
      fprintf(stderr, "watch_swarm: creating reader %ld: %s\n", r, dds_strretcode(readers[r]));
      return 2;
    }
    dds_waitset_attach(waitset, dds_create_readcondition(readers[r], DDS_ANY_STATE), r);
  }

  double sum_error[kMaxVehicles] = {0};
  long done = 0;
  const dds_time_t until = dds_time() + DDS_SECS(timeout_s);
  void* samples[kBatch] = {NULL};
  dds_sample_info_t infos[kBatch];
  while (done < steps && dds_time() < until) {
    dds_waitset_wait_until(waitset, NULL, 0, until);
    for (long r = 0; r <= vehicles; ++r) {
      const dds_return_t n = dds_take(readers[r], samples, infos, kBatch, kBatch);
      for (dds_return_t s = 0; s < n; ++s) {
        if (!infos[s].valid_data) continue;
        if (r == 0) {
          const swarmtrack_msg_GroundTruth* g = samples[s];
          if (g->target_count == 0 || g->target_count > 8) continue; /* no target, or an invalid count */
          StepSlot* slot = SlotOf(g->step);
          slot->target[0] = g->targets[0].position[0];
          slot->target[1] = g->targets[0].position[1];
          Complete(slot, vehicles, sum_error, &done);
        } else {
          const swarmtrack_msg_TargetEstimate* e = samples[s];
          if (!e->valid || e->vehicle != (uint32_t)(r - 1) || !isfinite(e->position[0]) || !isfinite(e->position[1])) {
            continue; /* no estimate yet (patrol), or not what this topic carries */
          }
          StepSlot* slot = SlotOf(e->step);
          slot->estimate[r - 1][0] = e->position[0];
          slot->estimate[r - 1][1] = e->position[1];
          Complete(slot, vehicles, sum_error, &done);
        }
      }
      if (n > 0) dds_return_loan(readers[r], samples, n);
    }
  }
  dds_delete(participant);
  printf("%ld of %ld steps complete; mean error", done, steps);
  for (long v = 0; v < vehicles; ++v) printf(" v%ld %.3f m", v, done > 0 ? sum_error[v] / (double)done : NAN);
  printf("\n");
  return done >= steps ? 0 : 1;
}
