/* magtensor-cyclone-peer: an Eclipse Cyclone DDS (C API) application built from the suite's
 * IDL with idlc, used by the interop tests (tests/interop/interop_test.py) to show that a
 * foreign DDS implementation can do with the suite everything a Fast DDS one can, using only
 * what idl/TOPICS.md says (topic names, type names, QoS).
 *
 *   sub  DOMAIN DIR TENSORS LINGER_S TIMEOUT_S  readers of tensor, calibration, target_estimate, target
 *        and status; writes DIR/ROLE.jsonl in magtensor-record's format (RECORDING.md) until
 *        TENSORS tensors arrived and LINGER_S more seconds passed (exit 0), or TIMEOUT_S (3)
 *   late DOMAIN TIMEOUT_S COMPONENT   once the participant has discovered COMPONENT (the
 *        identifier: its status arrived), a calibration reader joins; prints the time until the
 *        current calibration (TRANSIENT_LOCAL) arrived, its version and the discovery time
 *        before: {"ms":..,"discovery_ms":..,"version":..}
 *   pub  DOMAIN CSV READERS  publishes the raw samples and navigation of an acquisition CSV
 *        (components/acquisition/FORMAT.md) once READERS raw-sample readers matched
 *   request DOMAIN KIND REQUEST_ID   one CalibrationRequest (KIND as in calibration.idl, e.g.
 *        REQUEST_IDENTIFY_NOW), after an identifier matched; waits for its acknowledgment
 *
 * Transport: set CYCLONEDDS_URI (deploy/cyclonedds/loopback.xml on one host). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "calibration.h"
#include "sensor.h"
#include "status.h"
#include "target.h"
#include "tensor.h"

static volatile sig_atomic_t stop_requested = 0;
static void on_signal(int s) { (void)s; stop_requested = 1; }

static void die(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_peer: %s failed: %s\n", what, dds_strretcode(rc));
  exit(1);
}
static dds_entity_t check_entity(dds_entity_t e, const char* what) {
  if (e < 0) die(what, e);
  return e;
}
static int64_t wall_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}
static double mono_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- QoS: exactly what idl/TOPICS.md asks of a foreign endpoint ------------------------- */
static dds_qos_t* topic_qos(int transient_local, int depth, dds_duration_t deadline, int status_liveliness) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  if (deadline > 0) dds_qset_deadline(q, deadline);
  if (status_liveliness) dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(3));
  return q;
}

/* ---- JSON output in the schema of components/tools/topic_json.cpp ----------------------- */
static void jnum(FILE* f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fputs("null", f);
}
static void jstr(FILE* f, const char* s) {
  fputc('"', f);
  for (; *s; ++s) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
    else if (c < 0x20) fprintf(f, "\\u%04x", c);
    else fputc(c, f);
  }
  fputc('"', f);
}
static void jdarr(FILE* f, const double* v, size_t n) {
  fputc('[', f);
  for (size_t i = 0; i < n; ++i) {
    if (i) fputc(',', f);
    jnum(f, v[i]);
  }
  fputc(']', f);
}
static void jvec(FILE* f, const magtensor_msg_Vector3* v) {
  fputs("{\"x\":", f); jnum(f, v->x); fputs(",\"y\":", f); jnum(f, v->y); fputs(",\"z\":", f); jnum(f, v->z); fputc('}', f);
}
static void jmat(FILE* f, const magtensor_msg_Matrix3* m) { fputs("{\"m\":", f); jdarr(f, m->m, 9); fputc('}', f); }
static void jinv(FILE* f, const magtensor_msg_TensorInvariants* v) {
  fputs("{\"trace\":", f); jnum(f, v->trace); fputs(",\"asymmetry_norm\":", f); jnum(f, v->asymmetry_norm);
  fputs(",\"contraction\":", f); jnum(f, v->contraction); fputc('}', f);
}
static const char* kCalibrationKind[] = {"CALIBRATION_NONE", "CALIBRATION_LINEARISED", "CALIBRATION_SENSOR_LEVEL"};
static const char* kState[] = {"STATE_STARTING", "STATE_RUNNING", "STATE_IDLE", "STATE_ERROR", "STATE_STOPPING"};
static const char* kRequestKind[] = {"REQUEST_START_MANOEUVRE", "REQUEST_STOP_MANOEUVRE", "REQUEST_START_TARGET_WINDOW",
                                     "REQUEST_STOP_TARGET_WINDOW", "REQUEST_IDENTIFY_NOW", "REQUEST_RESET"};

static void write_tensor(FILE* f, const magtensor_msg_TensorSample* t) {
  fprintf(f, "{\"array_id\":%" PRIu32 ",\"sequence_number\":%" PRIu64 ",\"source_timestamp_ns\":%" PRId64
             ",\"compensation_timestamp_ns\":%" PRId64 ",\"raw_gradient\":",
          t->array_id, t->sequence_number, t->source_timestamp_ns, t->compensation_timestamp_ns);
  jmat(f, &t->raw_gradient); fputs(",\"raw_invariants\":", f); jinv(f, &t->raw_invariants);
  fprintf(f, ",\"compensated_valid\":%s,\"compensated_gradient\":", t->compensated_valid ? "true" : "false");
  jmat(f, &t->compensated_gradient); fputs(",\"compensated_invariants\":", f); jinv(f, &t->compensated_invariants);
  fputs(",\"calibrated_field\":", f); jvec(f, &t->calibrated_field);
  fprintf(f, ",\"calibration_version\":%" PRIu64 ",\"calibration_method\":", t->calibration_version);
  jstr(f, t->calibration_method); fputc('}', f);
}
static void write_calibration(FILE* f, const magtensor_msg_Calibration* c) {
  fprintf(f, "{\"array_id\":%" PRIu32 ",\"version\":%" PRIu64 ",\"timestamp_ns\":%" PRId64 ",\"method\":",
          c->array_id, c->version, c->timestamp_ns);
  jstr(f, c->method); fputs(",\"identifier\":", f); jstr(f, c->identifier);
  fprintf(f, ",\"kind\":\"%s\",\"e\":", (unsigned)c->kind < 3 ? kCalibrationKind[c->kind] : "?");
  jdarr(f, c->e, 27); fputs(",\"f\":", f); jmat(f, &c->f); fputs(",\"sensors\":[", f);
  for (int i = 0; i < 4; ++i) {
    fputs(i ? ",{\"m\":" : "{\"m\":", f); jmat(f, &c->sensors[i].m); fputs(",\"offset\":", f);
    jvec(f, &c->sensors[i].offset); fputc('}', f);
  }
  fprintf(f, "],\"rank\":%" PRId32 ",\"parameter_count\":%" PRId32 ",\"undetermined\":[", c->rank, c->parameter_count);
  for (uint32_t i = 0; i < c->undetermined._length; ++i) {
    fputs(i ? ",{\"coefficients\":" : "{\"coefficients\":", f);
    jdarr(f, c->undetermined._buffer[i].coefficients._buffer, c->undetermined._buffer[i].coefficients._length);
    fputc('}', f);
  }
  fputs("],\"pinning\":", f); jstr(f, c->pinning); fputs(",\"residual_rms\":", f); jnum(f, c->residual_rms);
  fprintf(f, ",\"samples_used\":%" PRIu64 ",\"solver_status\":", c->samples_used); jstr(f, c->solver_status);
  fprintf(f, ",\"iterations\":%" PRId32 ",\"wall_ms\":", c->iterations); jnum(f, c->wall_ms);
  fputs(",\"eddy\":[", f);  /* METHOD §10, appended fields */
  for (int i = 0; i < 4; ++i) {
    if (i) fputc(',', f);
    jmat(f, &c->eddy[i]);
  }
  fputs("],\"eddy_sample_period_s\":", f); jnum(f, c->eddy_sample_period_s); fputc('}', f);
}
static void write_estimate(FILE* f, const magtensor_msg_TargetEstimate* e) {
  fprintf(f, "{\"array_id\":%" PRIu32 ",\"target_id\":%" PRIu32 ",\"first_sequence\":%" PRIu64 ",\"last_sequence\":%" PRIu64
             ",\"first_timestamp_ns\":%" PRId64 ",\"last_timestamp_ns\":%" PRId64 ",\"estimate_timestamp_ns\":%" PRId64
             ",\"position\":",
          e->array_id, e->target_id, e->first_sequence, e->last_sequence, e->first_timestamp_ns, e->last_timestamp_ns,
          e->estimate_timestamp_ns);
  jvec(f, &e->position); fputs(",\"moment\":", f); jvec(f, &e->moment);
  fputs(",\"position_covariance\":", f); jmat(f, &e->position_covariance);
  fputs(",\"moment_covariance\":", f); jmat(f, &e->moment_covariance);
  fputs(",\"quality\":", f); jnum(f, e->quality); fputs(",\"residual_rms\":", f); jnum(f, e->residual_rms);
  fprintf(f, ",\"calibration_version\":%" PRIu64 "}", e->calibration_version);
}
static void write_target(FILE* f, const magtensor_msg_Target* g) {
  fprintf(f, "{\"array_id\":%" PRIu32 ",\"target_id\":%" PRIu32 ",\"state\":\"%s\",\"first_sequence\":%" PRIu64
             ",\"last_sequence\":%" PRIu64 ",\"first_timestamp_ns\":%" PRId64 ",\"last_timestamp_ns\":%" PRId64
             ",\"update_timestamp_ns\":%" PRId64 ",\"position\":",
          g->array_id, g->target_id, g->state == magtensor_msg_TARGET_OPEN ? "TARGET_OPEN" : "TARGET_CLOSED",
          g->first_sequence, g->last_sequence, g->first_timestamp_ns, g->last_timestamp_ns, g->update_timestamp_ns);
  jvec(f, &g->position); fputs(",\"moment\":", f); jvec(f, &g->moment);
  fputs(",\"position_covariance\":", f); jmat(f, &g->position_covariance);
  fputs(",\"moment_covariance\":", f); jmat(f, &g->moment_covariance);
  fputs(",\"closest_range\":", f); jnum(f, g->closest_range);
  fprintf(f, ",\"samples\":%" PRIu32 ",\"fit_samples\":%" PRIu32 ",\"residual_rms\":", g->samples, g->fit_samples);
  jnum(f, g->residual_rms); fputs(",\"signal_rms\":", f); jnum(f, g->signal_rms);
  fputs(",\"noise\":", f); jnum(f, g->noise);
  fprintf(f, ",\"confident\":%s,\"overlapping\":%s,\"overlap_reasons\":%" PRIu32 ",\"quality_detail\":",
          g->confident ? "true" : "false", g->overlapping ? "true" : "false", g->overlap_reasons);
  jstr(f, g->quality_detail);
  fprintf(f, ",\"calibration_version\":%" PRIu64 ",\"pair_target_id\":%" PRIu32 "}", g->calibration_version,
          g->pair_target_id);
}
static void write_status(FILE* f, const magtensor_msg_ComponentStatus* s) {
  fputs("{\"component_name\":", f); jstr(f, s->component_name); fputs(",\"host\":", f); jstr(f, s->host);
  fprintf(f, ",\"process_id\":%" PRId32 ",\"timestamp_ns\":%" PRId64 ",\"state\":\"%s\",\"detail\":", s->process_id,
          s->timestamp_ns, (unsigned)s->state < 5 ? kState[s->state] : "?");
  jstr(f, s->detail);
  fprintf(f, ",\"received\":%" PRIu64 ",\"published\":%" PRIu64 ",\"rejected\":%" PRIu64 ",\"reject_reasons\":[",
          s->received, s->published, s->rejected);
  for (uint32_t i = 0; i < s->reject_reasons._length; ++i) {
    fputs(i ? ",{\"reason\":" : "{\"reason\":", f); jstr(f, s->reject_reasons._buffer[i].reason);
    fprintf(f, ",\"count\":%" PRIu64 "}", s->reject_reasons._buffer[i].count);
  }
  fprintf(f, "],\"deadline_missed\":%" PRIu64 ",\"liveliness_changed\":%" PRIu64 ",\"incompatible_qos\":%" PRIu64
             ",\"sample_lost\":%" PRIu64 ",\"sample_rejected\":%" PRIu64 ",\"queue_dropped\":%" PRIu64 ",\"qos_events\":[",
          s->deadline_missed, s->liveliness_changed, s->incompatible_qos, s->sample_lost, s->sample_rejected,
          s->queue_dropped);
  for (uint32_t i = 0; i < s->qos_events._length; ++i) {
    fputs(i ? ",{\"topic\":" : "{\"topic\":", f); jstr(f, s->qos_events._buffer[i].topic);
    fputs(",\"kind\":", f); jstr(f, s->qos_events._buffer[i].kind);
    fprintf(f, ",\"count\":%" PRIu64 "}", s->qos_events._buffer[i].count);
  }
  fputs("]}", f);
}

/* ---- sub ------------------------------------------------------------------------------- */
typedef void (*writer_fn)(FILE*, const void*);
struct sub_topic {
  const char* role;
  const char* topic;
  const dds_topic_descriptor_t* desc;
  writer_fn write;
  int transient_local, depth, status_liveliness;
  dds_duration_t deadline;
  dds_entity_t reader;
  FILE* out;
  unsigned long count;
};

static int run_sub(dds_domainid_t domain, const char* dir, unsigned long tensors, double linger_s, double timeout_s) {
  struct sub_topic t[] = {
      {"tensor", "magtensor/tensor", &magtensor_msg_TensorSample_desc, (writer_fn)write_tensor, 0, 100, 0, DDS_MSECS(250), 0, NULL, 0},
      {"calibration", "magtensor/calibration", &magtensor_msg_Calibration_desc, (writer_fn)write_calibration, 1, 1, 0, 0, 0, NULL, 0},
      {"target_estimate", "magtensor/target_estimate", &magtensor_msg_TargetEstimate_desc, (writer_fn)write_estimate, 1, 16, 0, 0, 0, NULL, 0},
      {"target", "magtensor/target", &magtensor_msg_Target_desc, (writer_fn)write_target, 1, 1, 0, 0, 0, NULL, 0},
      {"status", "magtensor/status", &magtensor_msg_ComponentStatus_desc, (writer_fn)write_status, 1, 1, 1, 0, 0, NULL, 0},
  };
  const int n = (int)(sizeof t / sizeof t[0]);
  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "dds_create_participant");
  dds_entity_t ws = check_entity(dds_create_waitset(p), "dds_create_waitset");
  for (int i = 0; i < n; ++i) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.jsonl", dir, t[i].role);
    t[i].out = fopen(path, "w");
    if (!t[i].out) {
      fprintf(stderr, "cyclone_peer: cannot write %s: %s\n", path, strerror(errno));
      return 2;
    }
    fprintf(t[i].out, "{\"magtensor_recording\":1,\"role\":\"%s\",\"topic\":\"%s\",\"type\":\"%s\",\"writer\":\"cyclone_peer\"}\n",
            t[i].role, t[i].topic, t[i].desc->m_typename);
    dds_entity_t topic = check_entity(dds_create_topic(p, t[i].desc, t[i].topic, NULL, NULL), "dds_create_topic");
    dds_qos_t* q = topic_qos(t[i].transient_local, t[i].depth, t[i].deadline, t[i].status_liveliness);
    t[i].reader = check_entity(dds_create_reader(p, topic, q, NULL), "dds_create_reader");
    dds_delete_qos(q);
    dds_entity_t rc = check_entity(dds_create_readcondition(t[i].reader, DDS_ANY_STATE), "dds_create_readcondition");
    dds_waitset_attach(ws, rc, i);
  }
  fprintf(stderr, "cyclone_peer: event=readers_created\n");
  const double start = mono_s();
  double met_at = -1;
  int tensor_matched = 0;
  while (!stop_requested) {
    dds_subscription_matched_status_t ms;
    if (!tensor_matched && dds_get_subscription_matched_status(t[0].reader, &ms) == DDS_RETCODE_OK &&
        ms.current_count > 0) {
      tensor_matched = 1;
      fprintf(stderr, "cyclone_peer: event=tensor_writer_matched writers=%u\n", (unsigned)ms.current_count);
    }
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(50));
    for (int i = 0; i < n; ++i) {
      void* samples[16] = {NULL};
      dds_sample_info_t infos[16];
      int got;
      while ((got = dds_take(t[i].reader, samples, infos, 16, 16)) > 0) {
        for (int k = 0; k < got; ++k) {
          if (!infos[k].valid_data) continue;
          fprintf(t[i].out, "{\"t_ns\":%" PRId64 ",\"sample\":", wall_ns());
          t[i].write(t[i].out, samples[k]);
          fputs("}\n", t[i].out);
          ++t[i].count;
        }
        dds_return_loan(t[i].reader, samples, got);
      }
      fflush(t[i].out);
    }
    const double now = mono_s();
    if (met_at < 0 && t[0].count >= tensors) {
      met_at = now;
      fprintf(stderr, "cyclone_peer: event=tensors_received count=%lu\n", t[0].count);
    }
    if (met_at >= 0 && now - met_at >= linger_s) break;
    if (met_at < 0 && now - start > timeout_s) {
      fprintf(stderr, "cyclone_peer: timeout with %lu of %lu tensors\n", t[0].count, tensors);
      dds_delete(p);
      return 3;
    }
  }
  for (int i = 0; i < n; ++i) {
    fprintf(stderr, "cyclone_peer: event=recorded role=%s count=%lu\n", t[i].role, t[i].count);
    fclose(t[i].out);
  }
  dds_delete(p);
  return 0;
}

/* ---- late: time to the current calibration ------------------------------------------- */
/* A reader that joins late, in an application already in the domain: the participant first
 * discovers the identifier (its status arrives: discovery_ms), then the calibration reader is
 * created and timed until the current calibration arrives (ms). */
static int run_late(dds_domainid_t domain, double timeout_s, const char* component) {
  const double t0 = mono_s();
  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "dds_create_participant");
  dds_entity_t st = check_entity(
      dds_create_topic(p, &magtensor_msg_ComponentStatus_desc, "magtensor/status", NULL, NULL), "dds_create_topic");
  dds_qos_t* sq = topic_qos(1, 1, 0, 1);
  dds_entity_t sr = check_entity(dds_create_reader(p, st, sq, NULL), "dds_create_reader");
  dds_delete_qos(sq);
  /* Discovered = the status of `component` (the calibration's writer) has arrived. */
  int found = 0;
  while (!found) {
    if (stop_requested || mono_s() - t0 > timeout_s) {
      fprintf(stderr, "cyclone_peer: no status of %s within %.1f s\n", component, timeout_s);
      dds_delete(p);
      return 3;
    }
    void* samples[8] = {NULL};
    dds_sample_info_t info[8];
    int got = dds_take(sr, samples, info, 8, 8);
    for (int k = 0; k < got; ++k)
      if (info[k].valid_data && strcmp(((const magtensor_msg_ComponentStatus*)samples[k])->component_name, component) == 0)
        found = 1;
    if (got > 0) dds_return_loan(sr, samples, got);
    if (!found) dds_sleepfor(DDS_MSECS(2));
  }
  dds_subscription_matched_status_t ms;
  const double discovery_ms = 1000.0 * (mono_s() - t0);
  dds_entity_t topic = check_entity(
      dds_create_topic(p, &magtensor_msg_Calibration_desc, "magtensor/calibration", NULL, NULL), "dds_create_topic");
  dds_qos_t* q = topic_qos(1, 1, 0, 0);
  const double start = mono_s();
  dds_entity_t r = check_entity(dds_create_reader(p, topic, q, NULL), "dds_create_reader");
  dds_delete_qos(q);
  double matched_ms = -1;
  while (!stop_requested && mono_s() - start < timeout_s) {
    if (matched_ms < 0 && dds_get_subscription_matched_status(r, &ms) == DDS_RETCODE_OK && ms.current_count > 0)
      matched_ms = 1000.0 * (mono_s() - start);
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    int got = dds_take(r, samples, info, 1, 1);
    if (got > 0 && info[0].valid_data) {
      const magtensor_msg_Calibration* c = samples[0];
      printf("{\"ms\":%.1f,\"matched_ms\":%.1f,\"discovery_ms\":%.1f,\"version\":%" PRIu64 ",\"method\":",
             1000.0 * (mono_s() - start), matched_ms, discovery_ms, c->version);
      jstr(stdout, c->method);
      printf("}\n");
      dds_return_loan(r, samples, got);
      dds_delete(p);
      return 0;
    }
    if (got > 0) dds_return_loan(r, samples, got);
    dds_sleepfor(DDS_MSECS(2));
  }
  fprintf(stderr, "cyclone_peer: no calibration within %.1f s\n", timeout_s);
  dds_delete(p);
  return 3;
}

/* ---- pub: raw samples and navigation from an acquisition CSV ------------------------- */
static int parse_phase(const char* s, magtensor_msg_Phase* out) {
  static const char* names[] = {"unspecified", "calibration_manoeuvre", "target_window", "survey"};
  for (int i = 0; i < 4; ++i)
    if (strcmp(s, names[i]) == 0) {
      *out = (magtensor_msg_Phase)i;
      return 1;
    }
  return 0;
}

static int wait_matched(dds_entity_t writer, uint32_t wanted, double timeout_s) {
  const double start = mono_s();
  while (!stop_requested && mono_s() - start < timeout_s) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK && st.current_count >= wanted) return 1;
    dds_sleepfor(DDS_MSECS(20));
  }
  return 0;
}

static int run_pub(dds_domainid_t domain, const char* csv, uint32_t readers) {
  FILE* in = fopen(csv, "r");
  if (!in) {
    fprintf(stderr, "cyclone_peer: cannot read %s: %s\n", csv, strerror(errno));
    return 2;
  }
  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "dds_create_participant");
  dds_entity_t traw = check_entity(
      dds_create_topic(p, &magtensor_msg_RawArraySample_desc, "magtensor/raw_array_sample", NULL, NULL), "topic");
  dds_entity_t tnav = check_entity(
      dds_create_topic(p, &magtensor_msg_NavigationState_desc, "magtensor/navigation", NULL, NULL), "topic");
  /* sensor_10hz writer side: the deadline must be offered, or the suite's readers refuse us. */
  dds_qos_t* q = topic_qos(0, 100, DDS_MSECS(250), 0);
  dds_entity_t wraw = check_entity(dds_create_writer(p, traw, q, NULL), "dds_create_writer");
  dds_entity_t wnav = check_entity(dds_create_writer(p, tnav, q, NULL), "dds_create_writer");
  dds_delete_qos(q);
  if (!wait_matched(wraw, readers, 30) || !wait_matched(wnav, 0, 1)) {
    fprintf(stderr, "cyclone_peer: fewer than %u raw-sample readers matched\n", readers);
    dds_delete(p);
    return 3;
  }
  char line[8192];
  unsigned long sent = 0, lineno = 0;
  while (fgets(line, sizeof line, in) && !stop_requested) {
    ++lineno;
    if (line[0] == '#' || line[0] == '\n' || strncmp(line, "array_id", 8) == 0) continue;
    magtensor_msg_RawArraySample raw;
    magtensor_msg_NavigationState nav;
    memset(&raw, 0, sizeof raw);
    memset(&nav, 0, sizeof nav);
    char phase[64];
    double v[19];
    int used = 0;
    if (sscanf(line, "%" SCNu32 ",%" SCNu64 ",%" SCNd64 ",%63[^,],%n", &raw.array_id, &raw.sequence_number,
               &raw.timestamp_ns, phase, &used) != 4 || !parse_phase(phase, &raw.phase)) {
      fprintf(stderr, "cyclone_peer: %s:%lu: bad line\n", csv, lineno);
      return 2;
    }
    const char* s = line + used;
    for (int i = 0; i < 19; ++i) {
      char* end;
      v[i] = strtod(s, &end);
      if (end == s) {
        fprintf(stderr, "cyclone_peer: %s:%lu: field %d is not a number\n", csv, lineno, 5 + i);
        return 2;
      }
      s = end + (*end == ',');
    }
    for (int k = 0; k < 4; ++k) {
      raw.raw[k].x = v[3 * k];
      raw.raw[k].y = v[3 * k + 1];
      raw.raw[k].z = v[3 * k + 2];
    }
    nav.array_id = raw.array_id;
    nav.sequence_number = raw.sequence_number;
    nav.timestamp_ns = raw.timestamp_ns;
    nav.position.x = v[12]; nav.position.y = v[13]; nav.position.z = v[14];
    nav.attitude.w = v[15]; nav.attitude.x = v[16]; nav.attitude.y = v[17]; nav.attitude.z = v[18];
    /* navigation first: a consumer joining on sequence_number has the pose when the sample comes */
    dds_return_t rc = dds_write(wnav, &nav);
    if (rc != DDS_RETCODE_OK) die("dds_write(navigation)", rc);
    rc = dds_write(wraw, &raw);
    if (rc != DDS_RETCODE_OK) die("dds_write(raw)", rc);
    /* Reliable KEEP_LAST 100: never run more than the history ahead of the readers; like the
     * acquisition's flow_window, wait for acknowledgments every 50 samples (half the depth). */
    if (++sent % 50 == 0 && (rc = dds_wait_for_acks(wraw, DDS_SECS(10))) != DDS_RETCODE_OK) die("dds_wait_for_acks", rc);
  }
  fclose(in);
  dds_return_t rc = dds_wait_for_acks(wraw, DDS_SECS(10));
  if (rc != DDS_RETCODE_OK) die("dds_wait_for_acks", rc);
  dds_wait_for_acks(wnav, DDS_SECS(10));
  fprintf(stderr, "cyclone_peer: event=published samples=%lu\n", sent);
  printf("{\"published\":%lu}\n", sent);
  dds_delete(p);
  return 0;
}

/* ---- request ------------------------------------------------------------------------ */
static int run_request(dds_domainid_t domain, const char* kind, uint64_t request_id) {
  int k = -1;
  for (int i = 0; i < 6; ++i)
    if (strcmp(kind, kRequestKind[i]) == 0) k = i;
  if (k < 0) {
    fprintf(stderr, "cyclone_peer: unknown request kind %s\n", kind);
    return 2;
  }
  dds_entity_t p = check_entity(dds_create_participant(domain, NULL, NULL), "dds_create_participant");
  dds_entity_t t = check_entity(
      dds_create_topic(p, &magtensor_msg_CalibrationRequest_desc, "magtensor/calibration_request", NULL, NULL), "topic");
  dds_qos_t* q = topic_qos(0, 32, 0, 0);
  dds_entity_t w = check_entity(dds_create_writer(p, t, q, NULL), "dds_create_writer");
  dds_delete_qos(q);
  if (!wait_matched(w, 1, 30)) {
    fprintf(stderr, "cyclone_peer: no identifier matched the request writer\n");
    dds_delete(p);
    return 3;
  }
  magtensor_msg_CalibrationRequest r;
  memset(&r, 0, sizeof r);
  r.array_id = 1;
  r.request_id = request_id;
  r.timestamp_ns = wall_ns();
  r.kind = (magtensor_msg_RequestKind)k;
  snprintf(r.requester, sizeof r.requester, "cyclone_peer");
  dds_return_t rc = dds_write(w, &r);
  if (rc != DDS_RETCODE_OK) die("dds_write(request)", rc);
  rc = dds_wait_for_acks(w, DDS_SECS(10));
  fprintf(stderr, "cyclone_peer: event=request_sent kind=%s request_id=%" PRIu64 " acknowledged=%d\n", kind, request_id,
          rc == DDS_RETCODE_OK);
  dds_delete(p);
  return rc == DDS_RETCODE_OK ? 0 : 3;
}

int main(int argc, char** argv) {
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  if (argc >= 7 && strcmp(argv[1], "sub") == 0)
    return run_sub((dds_domainid_t)atoi(argv[2]), argv[3], strtoul(argv[4], NULL, 10), atof(argv[5]), atof(argv[6]));
  if (argc >= 5 && strcmp(argv[1], "late") == 0) return run_late((dds_domainid_t)atoi(argv[2]), atof(argv[3]), argv[4]);
  if (argc >= 5 && strcmp(argv[1], "pub") == 0)
    return run_pub((dds_domainid_t)atoi(argv[2]), argv[3], (uint32_t)strtoul(argv[4], NULL, 10));
  if (argc >= 5 && strcmp(argv[1], "request") == 0)
    return run_request((dds_domainid_t)atoi(argv[2]), argv[3], strtoull(argv[4], NULL, 10));
  fprintf(stderr,
          "usage: %s sub DOMAIN DIR TENSORS LINGER_S TIMEOUT_S | late DOMAIN TIMEOUT_S COMPONENT | pub DOMAIN CSV READERS |\n"
          "       request DOMAIN KIND REQUEST_ID   (CYCLONEDDS_URI selects the transport)\n",
          argv[0]);
  return 2;
}
