/* The stiffness_sweep task in MuJoCo, with the testbench's controller written in C:
 * target dynamics G = s^2 + Kv s + Kp on x, z and pitch, the compensator H (Tustin at the
 * control rate, as first-order sections) on the contact normal, computed torque from
 * MuJoCo's own M, bias and Jacobians, the sensed force cancelled, the guarded approach.
 *
 *   loop MODEL.xml DT DURATION SECTIONS < cases
 *
 * SECTIONS: "gain b0,b1,a1;b0,b1,a1;..." (each section (b0 + b1 z^-1)/(1 + a1 z^-1)).
 * cases: one K_E per line. Prints per case
 *   case I K_E FIRST_CONTACT FORCE_RMS STEADY_STATE FINAL_FORCE
 * and at the end "wall SECONDS" (the stepping only, model loading excluded).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#define KP 1600.0
#define KV 80.0
#define F_D 10.0
#define THRESHOLD 0.1
#define EVALUATE_FROM 1.0
#define CONTROL_DT 1e-3
/* the approach: a quintic over T covering gap - margin, ending at V, then on at V */
#define GAP 0.03
#define MARGIN 0.007
#define T_APPROACH 0.4
#define V_APPROACH 0.02
#define MAXSEC 16
#define MAXCASE 100000

static int nsec;
static double gain, b0[MAXSEC], b1[MAXSEC], a1[MAXSEC], state[MAXSEC];

static double filter(double x) {
  double y = gain * x;
  for (int i = 0; i < nsec; i++) {
    /* transposed direct form II of one first-order section */
    double out = b0[i] * y + state[i];
    state[i] = b1[i] * y - a1[i] * out;
    y = out;
  }
  return y;
}

static void approach(double t, double* s, double* sd, double* sdd) {
  double l = GAP - MARGIN, T = T_APPROACH, v = V_APPROACH;
  if (t >= T) {
    *s = l + v * (t - T);
    *sd = v;
    *sdd = 0;
    return;
  }
  double t3 = T * T * T, t2 = T * T;
  double c3 = (10 * l - 4 * v * T) / t3, c4 = (-15 * l + 7 * v * T) / (t3 * T);
  double c5 = (6 * l - 3 * v * T) / (t3 * t2);
  *s = ((c5 * t + c4) * t + c3) * t * t * t;
  *sd = ((5 * c5 * t + 4 * c4) * t + 3 * c3) * t * t;
  *sdd = ((20 * c5 * t + 12 * c4) * t + 6 * c3) * t;
}

/* solve the 3x3 system A x = b by Gaussian elimination with partial pivoting */
static void solve3(double A[3][3], double b[3], double x[3]) {
  for (int c = 0; c < 3; c++) {
    int p = c;
    for (int r = c + 1; r < 3; r++)
      if (fabs(A[r][c]) > fabs(A[p][c])) p = r;
    for (int k = 0; k < 3; k++) {
      double t = A[c][k];
      A[c][k] = A[p][k];
      A[p][k] = t;
    }
    double t = b[c];
    b[c] = b[p];
    b[p] = t;
    for (int r = c + 1; r < 3; r++) {
      double f = A[r][c] / A[c][c];
      for (int k = c; k < 3; k++) A[r][k] -= f * A[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int r = 2; r >= 0; r--) {
    double s = b[r];
    for (int k = r + 1; k < 3; k++) s -= A[r][k] * x[k];
    x[r] = s / A[r][r];
  }
}

static double normal_force(const mjModel* m, mjData* d, int ee, int box) {
  double f = 0, frame[6];
  for (int i = 0; i < d->ncon; i++) {
    const mjContact* c = &d->contact[i];
    if ((c->geom1 == ee && c->geom2 == box) || (c->geom1 == box && c->geom2 == ee)) {
      mj_contactForce(m, d, i, frame);
      f += frame[0];
    }
  }
  return f;
}

typedef struct { double first_contact, force_rms, steady_state, final_force; } Result;

static Result run_case(const mjModel* m0, mjModel* m, mjData* d, double k_e, double duration,
                       const double* q0, int ee, int box, int site, int box_jnt, double* f_log) {
  (void)m0;
  m->jnt_stiffness[box_jnt] = k_e;
  mj_resetData(m, d);
  for (int i = 0; i < 3; i++) d->qpos[i] = q0[i];
  mj_forward(m, d);
  double x0 = d->site_xpos[3 * site], z0 = d->site_xpos[3 * site + 2];
  double pitch0 = q0[0] + q0[1] + q0[2];
  int nv = m->nv, period = (int)lround(CONTROL_DT / m->opt.timestep);
  int steps = (int)lround(duration / m->opt.timestep);
  double jacp[3 * 8], jacr[3 * 8], jdp[3 * 8], jdr[3 * 8], M[8 * 8];
  double tau[3] = {0, 0, 0}, f_s = 0, since = -1, frozen = 0;
  memset(state, 0, sizeof state);
  for (int n = 0; n < steps; n++) {
    mj_step1(m, d);
    if (n % period == 0) {
      double t = d->time;
      if (since < 0 && f_s > THRESHOLD && n >= 10 * period) {
        since = t;
        double s, sd, sdd;
        approach(t, &s, &sd, &sdd);
        frozen = s;
      }
      double s_d, sd_d, sdd_d, h_out = 0;
      if (since < 0) {
        approach(t, &s_d, &sd_d, &sdd_d);
      } else {
        s_d = frozen, sd_d = 0, sdd_d = 0;
        h_out = filter(f_s - F_D);
      }
      mj_jacSite(m, d, jacp, jacr, site);
      mj_jacDot(m, d, jdp, jdr, d->site_xpos + 3 * site, m->site_bodyid[site]);
      mj_fullM(m, d, M);
      double v[3] = {0, 0, 0}, jdqd[3] = {0, 0, 0}, J[3][3];
      for (int c = 0; c < 3; c++) {
        J[0][c] = jacp[c], J[1][c] = jacp[2 * nv + c], J[2][c] = jacr[nv + c];
        double qd = d->qvel[c];
        v[0] += J[0][c] * qd, v[1] += J[1][c] * qd, v[2] += J[2][c] * qd;
        jdqd[0] += jdp[c] * qd, jdqd[1] += jdp[2 * nv + c] * qd, jdqd[2] += jdr[nv + c] * qd;
      }
      double x = d->site_xpos[3 * site], z = d->site_xpos[3 * site + 2];
      double pitch = d->qpos[0] + d->qpos[1] + d->qpos[2];
      /* inward normal -z: depth s = z0 - z */
      double a[3];
      a[0] = KV * (0 - v[0]) + KP * (x0 - x) - jdqd[0];
      a[1] = -sdd_d + KV * (-sd_d - v[1]) + KP * (z0 - s_d - z) + h_out - jdqd[1];
      a[2] = KV * (0 - v[2]) + KP * (pitch0 - pitch) - jdqd[2];
      double A[3][3], qdd[3];
      memcpy(A, J, sizeof A);
      solve3(A, a, qdd);
      for (int r = 0; r < 3; r++) {
        tau[r] = d->qfrc_bias[r];
        for (int c = 0; c < 3; c++) tau[r] += M[r * nv + c] * qdd[c];
        /* cancel the sensed push, -f_s along z, through J^T */
        tau[r] += J[1][r] * (-f_s);
      }
    }
    for (int i = 0; i < 3; i++) d->qfrc_applied[i] = tau[i];
    mj_step2(m, d);
    f_s = normal_force(m, d, ee, box);
    f_log[n] = f_s;
  }
  Result r = {since, NAN, NAN, f_s};
  if (since < 0) return r;
  double dt = m->opt.timestep, sum = 0, tail = 0;
  int count = 0, tails = 0;
  for (int n = 0; n < steps; n++) {
    double t = (n + 1) * dt, e = F_D - f_log[n];
    if (t >= since + EVALUATE_FROM) sum += e * e, count++;
    if (t >= since && t >= duration - 0.1 * duration) tail += e, tails++;
  }
  r.force_rms = sqrt(sum / (count ? count : 1));
  r.steady_state = fabs(tail / (tails ? tails : 1));
  return r;
}

int main(int argc, char** argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: loop MODEL.xml DT DURATION SECTIONS < cases\n");
    return 2;
  }
  char err[1000];
  mjModel* m = mj_loadXML(argv[1], NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "%s\n", err);
    return 2;
  }
  m->opt.timestep = atof(argv[2]);
  double duration = atof(argv[3]);
  char* spec = argv[4];
  gain = strtod(spec, &spec);
  for (nsec = 0; *spec && nsec < MAXSEC; nsec++) {
    b0[nsec] = strtod(spec + 1, &spec);
    b1[nsec] = strtod(spec + 1, &spec);
    a1[nsec] = strtod(spec + 1, &spec);
  }
  mjData* d = mj_makeData(m);
  int ee = mj_name2id(m, mjOBJ_GEOM, "ee"), box = mj_name2id(m, mjOBJ_GEOM, "box");
  int site = mj_name2id(m, mjOBJ_SITE, "ee"), box_jnt = mj_name2id(m, mjOBJ_JOINT, "slide");
  double q0[3] = {-0.3, 1.2, 0.6707963267948966};
  static double k[MAXCASE];
  int cases = 0;
  while (cases < MAXCASE && scanf("%lf", &k[cases]) == 1) cases++;
  double* f_log = malloc(sizeof(double) * (size_t)(duration / m->opt.timestep + 2));
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (int i = 0; i < cases; i++) {
    Result r = run_case(m, m, d, k[i], duration, q0, ee, box, site, box_jnt, f_log);
    printf("case %d %.17g %.17g %.17g %.17g %.17g\n", i, k[i], r.first_contact, r.force_rms,
           r.steady_state, r.final_force);
  }
  clock_gettime(CLOCK_MONOTONIC, &t1);
  printf("wall %.6f\n", (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec));
  free(f_log);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
