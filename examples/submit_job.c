/* submit_job — any DDS application can plan grasps with dtgrasp.
 *
 * A plain C program built against the generated topic types only (idl/, compiled by
 * Cyclone's idlc) and Cyclone DDS's C API, no dtgrasp library: it reads a triangle mesh
 * from an OBJ file (metres), publishes a JobRequest with the default planner parameters
 * (the DEFAULT_* constants of idl/job.idl), follows the job's JobStatus and prints the
 * GraspSet when it comes.
 *
 *   submit_job MESH.obj [JOB_ID] [TIMEOUT_S] [DOMAIN]
 *
 * Exit codes: 0 done, 1 the job failed or timed out, 2 bad usage or an unreadable mesh.
 * Run it with the configuration the pipeline uses (CYCLONEDDS_URI; for a local system
 * the loopback one, config/cyclonedds-local.xml).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "dtgrasp.h"

/* --- a minimal OBJ reader: "v x y z" and "f a b c ..." (fans; a/b/c forms; 1-based) --- */
typedef struct {
  double* v;
  size_t nv, cv;
  uint32_t* t;
  size_t nt, ct;
} mesh_t;

static int push_double(mesh_t* m, double x) {
  if (m->nv == m->cv) {
    m->cv = m->cv ? 2 * m->cv : 1024;
    double* p = realloc(m->v, m->cv * sizeof *p);
    if (!p) return 0;
    m->v = p;
  }
  m->v[m->nv++] = x;
  return 1;
}

static int push_index(mesh_t* m, uint32_t i) {
  if (m->nt == m->ct) {
    m->ct = m->ct ? 2 * m->ct : 1024;
    uint32_t* p = realloc(m->t, m->ct * sizeof *p);
    if (!p) return 0;
    m->t = p;
  }
  m->t[m->nt++] = i;
  return 1;
}

static int read_obj(const char* path, mesh_t* m) {
  FILE* f = fopen(path, "r");
  if (!f) return 0;
  char line[4096];
  while (fgets(line, sizeof line, f)) {
    if (line[0] == 'v' && line[1] == ' ') {
      double x, y, z;
      if (sscanf(line + 2, "%lf %lf %lf", &x, &y, &z) != 3) goto bad;
      if (!push_double(m, x) || !push_double(m, y) || !push_double(m, z)) goto bad;
    } else if (line[0] == 'f' && line[1] == ' ') {
      long idx[256];
      int n = 0;
      for (char* tok = strtok(line + 2, " \t\r\n"); tok && n < 256; tok = strtok(NULL, " \t\r\n")) {
        idx[n++] = strtol(tok, NULL, 10) - 1; /* "7/1/3" reads as 7 */
      }
      for (int k = 1; k + 1 < n; ++k) {
        if (idx[0] < 0 || idx[k] < 0 || idx[k + 1] < 0) goto bad;
        if (!push_index(m, (uint32_t)idx[0]) || !push_index(m, (uint32_t)idx[k]) ||
            !push_index(m, (uint32_t)idx[k + 1]))
          goto bad;
      }
    }
  }
  fclose(f);
  return m->nv > 0 && m->nt > 0;
bad:
  fclose(f);
  return 0;
}

/* QoS as dtgrasp's profiles (docs/dds.md): requests and per-job state are reliable,
 * transient-local, keep-last 1 per job. */
static dds_qos_t* state_qos(void) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_writer_data_lifecycle(q, false);
  return q;
}

static int64_t now_us(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static const char* state_name(dtgrasp_msg_JobState s) {
  switch (s) {
    case dtgrasp_msg_JOB_QUEUED: return "queued";
    case dtgrasp_msg_JOB_DECOMPOSING: return "decomposing";
    case dtgrasp_msg_JOB_SIMULATING: return "simulating";
    case dtgrasp_msg_JOB_RANKING: return "ranking";
    case dtgrasp_msg_JOB_DONE: return "done";
    case dtgrasp_msg_JOB_FAILED: return "failed";
    case dtgrasp_msg_JOB_CANCELLED: return "cancelled";
  }
  return "?";
}

int main(int argc, char** argv) {
  if (argc < 2 || argc > 5) {
    fprintf(stderr, "usage: submit_job MESH.obj [JOB_ID] [TIMEOUT_S] [DOMAIN]\n");
    return 2;
  }
  mesh_t mesh = {0};
  if (!read_obj(argv[1], &mesh)) {
    fprintf(stderr, "submit_job: %s: cannot read a triangle mesh (OBJ, metres)\n", argv[1]);
    return 2;
  }
  char job_id[dtgrasp_msg_MAX_JOB_ID_LENGTH + 1];
  if (argc > 2) {
    snprintf(job_id, sizeof job_id, "%s", argv[2]);
  } else {
    snprintf(job_id, sizeof job_id, "c-example-%lld", (long long)now_us());
  }
  const double timeout_s = argc > 3 ? atof(argv[3]) : 300.0;

  const dds_domainid_t domain = argc > 4 ? (dds_domainid_t)atoi(argv[4]) : DDS_DOMAIN_DEFAULT;
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "submit_job: dds_create_participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  dds_qos_t* qos = state_qos();
  const dds_entity_t request_topic = dds_create_topic(participant, &dtgrasp_msg_JobRequest_desc,
                                                      dtgrasp_msg_JOB_REQUEST_TOPIC, NULL, NULL);
  const dds_entity_t status_topic = dds_create_topic(participant, &dtgrasp_msg_JobStatus_desc,
                                                     dtgrasp_msg_JOB_STATUS_TOPIC, NULL, NULL);
  const dds_entity_t grasp_topic = dds_create_topic(participant, &dtgrasp_msg_GraspSet_desc,
                                                    dtgrasp_msg_GRASP_SET_TOPIC, NULL, NULL);
  const dds_entity_t writer = dds_create_writer(participant, request_topic, qos, NULL);
  /* Several services write a job's status: keep one sample per writer until taken. */
  dds_qos_t* status_qos = state_qos();
  dds_qset_history(status_qos, DDS_HISTORY_KEEP_LAST, 16);
  const dds_entity_t status_reader = dds_create_reader(participant, status_topic, status_qos, NULL);
  dds_delete_qos(status_qos);
  const dds_entity_t grasp_reader = dds_create_reader(participant, grasp_topic, qos, NULL);
  dds_delete_qos(qos);
  if (writer < 0 || status_reader < 0 || grasp_reader < 0) {
    fprintf(stderr, "submit_job: cannot create the DDS entities\n");
    dds_delete(participant);
    return 1;
  }

  /* The request: every field filled in (a zero is not read as "default"). */
  dtgrasp_msg_JobRequest request;
  memset(&request, 0, sizeof request);
  snprintf(request.job_id, sizeof request.job_id, "%s", job_id);
  snprintf(request.source, sizeof request.source, "%s", argv[1]);
  snprintf(request.hand, sizeof request.hand, "barrett");
  request.mesh.vertices._buffer = mesh.v;
  request.mesh.vertices._length = request.mesh.vertices._maximum = (uint32_t)mesh.nv;
  request.mesh.triangles._buffer = mesh.t;
  request.mesh.triangles._length = request.mesh.triangles._maximum = (uint32_t)mesh.nt;
  dtgrasp_msg_PlanParams* p = &request.params;
  p->leaves = dtgrasp_msg_DEFAULT_LEAVES;
  p->mode = dtgrasp_msg_PLAN_GREEDY;
  p->single_level = 0;
  p->quality_threshold = dtgrasp_msg_DEFAULT_QUALITY_THRESHOLD;
  p->top_k = dtgrasp_msg_DEFAULT_TOP_K;
  p->spacing = dtgrasp_msg_DEFAULT_SPACING;
  p->standoff = dtgrasp_msg_DEFAULT_STANDOFF;
  p->friction_mu = dtgrasp_msg_DEFAULT_FRICTION_MU;
  p->sample_points = dtgrasp_msg_DEFAULT_SAMPLE_POINTS;
  p->seed = dtgrasp_msg_DEFAULT_SEED;
  p->max_simulations = 0;
  p->max_candidates = dtgrasp_msg_DEFAULT_MAX_CANDIDATES;
  p->has_spread = false;
  p->spread = 0.0;
  p->position_tolerance = dtgrasp_msg_DEFAULT_POSITION_TOLERANCE;
  p->angle_tolerance_deg = dtgrasp_msg_DEFAULT_ANGLE_TOLERANCE_DEG;
  p->joint_tolerance_deg = dtgrasp_msg_DEFAULT_JOINT_TOLERANCE_DEG;
  p->compute_volume = true;
  p->refine_top = dtgrasp_msg_DEFAULT_REFINE_TOP; /* 0: no refinement; e.g. 10 to refine the best 10 */
  p->refine_per_grasp = dtgrasp_msg_DEFAULT_REFINE_PER_GRASP;
  p->refine_budget_share = dtgrasp_msg_DEFAULT_REFINE_BUDGET_SHARE;
  p->refine_algorithm = dtgrasp_msg_REFINE_COBYLA;
  p->has_aim = false; /* the hand's approach_aim; true and aim in [0, 1] to choose */
  p->aim = 0.0;
  request.stamp_us = now_us();
  const dds_return_t rc = dds_write(writer, &request);
  if (rc < 0) {
    fprintf(stderr, "submit_job: dds_write: %s\n", dds_strretcode(rc));
    dds_delete(participant);
    return 1;
  }
  printf("submitted %s: %zu vertices, %zu triangles\n", job_id, mesh.nv / 3, mesh.nt / 3);
  fflush(stdout);

  /* Wait on one waitset for statuses and grasp sets of any job; keep ours. */
  const dds_entity_t waitset = dds_create_waitset(participant);
  dds_waitset_attach(waitset, dds_create_readcondition(status_reader, DDS_ANY_STATE), 0);
  dds_waitset_attach(waitset, dds_create_readcondition(grasp_reader, DDS_ANY_STATE), 0);
  const int64_t deadline = now_us() + (int64_t)(timeout_s * 1e6);
  int code = 1;
  int last_state = -1;
  while (now_us() < deadline) {
    dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(500));
    void* samples[8] = {NULL};
    dds_sample_info_t infos[8];
    int n = dds_take(status_reader, samples, infos, 8, 8);
    for (int i = 0; i < n; ++i) {
      const dtgrasp_msg_JobStatus* s = samples[i];
      if (!infos[i].valid_data || strcmp(s->job_id, job_id) != 0) continue;
      if ((int)s->state > last_state) { /* states only advance (idl/job.idl) */
        last_state = (int)s->state;
        printf("status: %s %s\n", state_name(s->state), s->message);
        fflush(stdout);
      }
      if (s->state == dtgrasp_msg_JOB_FAILED || s->state == dtgrasp_msg_JOB_CANCELLED) {
        dds_return_loan(status_reader, samples, n);
        goto done;
      }
    }
    if (n > 0) dds_return_loan(status_reader, samples, n);
    memset(samples, 0, sizeof samples);
    n = dds_take(grasp_reader, samples, infos, 8, 8);
    for (int i = 0; i < n; ++i) {
      const dtgrasp_msg_GraspSet* g = samples[i];
      if (!infos[i].valid_data || strcmp(g->job_id, job_id) != 0) continue;
      printf("grasp set: %s, %u simulated, %u distinct, best epsilon %.6f\n", state_name(g->state), g->simulated,
             g->distinct, g->best_epsilon);
      for (uint32_t k = 0; k < g->grasps._length; ++k) {
        const dtgrasp_msg_RankedGrasp* r = &g->grasps._buffer[k];
        const double* t = r->result.X_OH.translation;
        printf("grasp %u: epsilon %.6f candidate %u/%u/%u level %u position %.4f %.4f %.4f\n", r->rank + 1, r->epsilon,
               r->candidate.id.node, r->candidate.id.point, r->candidate.id.orientation, r->level, t[0], t[1], t[2]);
      }
      code = g->state == dtgrasp_msg_JOB_DONE ? 0 : 1;
      dds_return_loan(grasp_reader, samples, n);
      goto done;
    }
    if (n > 0) dds_return_loan(grasp_reader, samples, n);
  }
  fprintf(stderr, "submit_job: no result for %s within %.0f s\n", job_id, timeout_s);
done:
  dds_delete(participant);
  free(mesh.v);
  free(mesh.t);
  return code;
}
