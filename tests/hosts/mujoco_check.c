/* mujoco_check.c -- checks of examples/hosts/mujoco_crash, run by ctest as `mujoco_check CHECK EXE`
 * (registered in examples/hosts/mujoco.cmake). Without an EXE (MuJoCo was not found when
 * configuring) it says so and exits 77, which the tests' SKIP_RETURN_CODE reports as skipped,
 * never as passed. Checks:
 *   host_vs_library  at dt = 1e-4 s the host's max crush and max deceleration are within 0.5 % of
 *                    the library's run of the same model (the acceptance bound), and so is the MRA
 *                    energy per device; all three within 1e-5, ten times the measured difference;
 *   coupling_order   the held-force coupling (--hold) converges with order 1 from 1e-3 to 1e-4 s;
 *   base_model       the structure alone in MuJoCo (RK4, dt = 1e-4 s) against the library's 1-DoF
 *                    base model to 1e-7: this is the MJCF model being the library's (RK4's own error
 *                    there is about 1e-12, the peaks' parabola about 1e-11);
 *   bad_arguments    a bad value, a missing value and an unknown option each make the program exit
 *                    non-zero with a message naming the argument, and print no CSV. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#define popen _popen
#define pclose _pclose
#define EXIT_CODE(status) (status)
#else
#include <sys/wait.h>
#define EXIT_CODE(status) (WIFEXITED(status) ? WEXITSTATUS(status) : 128)
#endif

#define SKIP 77
#define ROWS 3

typedef struct row {
  char name[32];
  double host, library;
} row;

typedef struct output {
  char text[8192];
  int exit_code;
} output;

/* Runs `"exe" args` with stderr joined to stdout; non-zero if it could not be started. */
static int run(const char *exe, const char *args, output *o) {
  char command[4096];
  FILE *p;
  size_t n;
  int status;
  snprintf(command, sizeof command, "\"%s\" %s 2>&1", exe, args);
  p = popen(command, "r");
  if (p == NULL) {
    fprintf(stderr, "could not run %s\n", command);
    return 1;
  }
  n = fread(o->text, 1, sizeof o->text - 1, p);
  o->text[n] = '\0';
  status = pclose(p);
  o->exit_code = EXIT_CODE(status);
  return 0;
}

/* The CSV rows of a successful run into rows[]; returns their number, or -1 (printed) on error. */
static int run_csv(const char *exe, const char *args, row *rows) {
  char full[1024];
  output o;
  const char *line;
  int n = 0;
  snprintf(full, sizeof full, "--csv %s", args);
  if (run(exe, full, &o) != 0)
    return -1;
  if (o.exit_code != 0 || strncmp(o.text, "quantity,host,library,unit\n", 27) != 0) {
    fprintf(stderr, "mujoco_crash %s exited with %d, printing:\n%s\n", full, o.exit_code, o.text);
    return -1;
  }
  for (line = strchr(o.text, '\n') + 1; *line != '\0' && n < ROWS; line = strchr(line, '\n') + 1) {
    if (sscanf(line, "%31[^,],%lf,%lf,", rows[n].name, &rows[n].host, &rows[n].library) != 3) {
      fprintf(stderr, "unreadable CSV row: %.80s\n", line);
      return -1;
    }
    n++;
    if (strchr(line, '\n') == NULL)
      break;
  }
  return n;
}

/* 0 if the row named `name` has |host - library| <= rtol*|library|; prints the numbers either way. */
static int check_row(const row *rows, int n, const char *name, double rtol) {
  int i;
  for (i = 0; i < n; i++) {
    if (strcmp(rows[i].name, name) == 0) {
      const double diff = fabs(rows[i].host - rows[i].library), allowed = rtol * fabs(rows[i].library);
      const int ok = diff <= allowed;
      printf("%-10s host %.10g  library %.10g  |difference| %.3e  allowed %.3e  %s\n", name, rows[i].host,
             rows[i].library, diff, allowed, ok ? "ok" : "FAILED");
      return !ok;
    }
  }
  printf("%s: no such row\n", name);
  return 1;
}

/* The acceptance bound (0.5 %), then ten times the difference measured with the default coupling
 * (about 1e-6 at this step, docs/hosts.md), which holding the force instead (about 8e-5) fails. */
static int host_vs_library(const char *exe) {
  static const char *const names[3] = {"max_crush", "max_decel", "mra_energy"};
  row rows[ROWS];
  const int n = run_csv(exe, "--dt 1e-4", rows);
  int i, failed = 0;
  if (n < 0)
    return 1;
  for (i = 0; i < 3; i++)
    failed |= check_row(rows, n, names[i], 5e-3);
  for (i = 0; i < 3; i++)
    failed |= check_row(rows, n, names[i], 1e-5);
  return failed;
}

/* The held force is a first-order coupling: its crush error falls by 10 (8 to 12 accepted, an
 * observed order 0.9 to 1.08) from dt = 1e-3 s to 1e-4 s. */
static int coupling_order(const char *exe) {
  row coarse[ROWS], fine[ROWS];
  double ratio;
  int ok;
  if (run_csv(exe, "--hold --dt 1e-3", coarse) < 1 || run_csv(exe, "--hold --dt 1e-4", fine) < 1)
    return 1;
  if (strcmp(coarse[0].name, "max_crush") != 0 || strcmp(fine[0].name, "max_crush") != 0) {
    printf("the first row is not max_crush\n");
    return 1;
  }
  ratio = fabs(coarse[0].host - coarse[0].library) / fabs(fine[0].host - fine[0].library);
  ok = ratio >= 8.0 && ratio <= 12.0;
  printf("held force, max_crush error: %.3e at dt = 1e-3 s, %.3e at 1e-4 s, ratio %.3f (order %.3f) %s\n",
         fabs(coarse[0].host - coarse[0].library), fabs(fine[0].host - fine[0].library), ratio, log10(ratio),
         ok ? "ok" : "FAILED, expected 8 to 12");
  return !ok;
}

static int base_model(const char *exe) {
  row rows[ROWS];
  const int n = run_csv(exe, "--base --dt 1e-4", rows);
  if (n < 0)
    return 1;
  return check_row(rows, n, "max_crush", 1e-7) | check_row(rows, n, "max_decel", 1e-7);
}

/* The program refuses args with a non-zero exit, a message containing `named`, and no CSV. */
static int refuses(const char *exe, const char *args, const char *named) {
  output o;
  int ok;
  if (run(exe, args, &o) != 0)
    return 1;
  ok = o.exit_code != 0 && strstr(o.text, named) != NULL && strncmp(o.text, "quantity,", 9) != 0 &&
       strstr(o.text, "\nquantity,") == NULL;
  printf("mujoco_crash %-28s exit %d, %s: %.*s\n", args, o.exit_code, ok ? "ok" : "FAILED",
         (int)strcspn(o.text, "\n"), o.text);
  return !ok;
}

static int bad_arguments(const char *exe) {
  return refuses(exe, "--csv --dt -1", "--dt") | refuses(exe, "--csv --dt 1e-1", "--dt") |
         refuses(exe, "--csv --speed abc", "--speed") | refuses(exe, "--csv --voltage nan", "--voltage") |
         refuses(exe, "--csv --voltage", "--voltage") | refuses(exe, "--csv --frobnicate", "--frobnicate");
}

int main(int argc, char **argv) {
  const char *check = argc > 1 ? argv[1] : "", *exe = argc > 2 ? argv[2] : "";
  if (exe[0] == '\0') {
    printf("MuJoCo is not installed: examples/hosts/mujoco_crash was not built, so '%s' is skipped\n"
           "(tests/hosts/install_mujoco.sh installs it; then configure again)\n",
           check);
    return SKIP;
  }
  if (strcmp(check, "host_vs_library") == 0)
    return host_vs_library(exe);
  if (strcmp(check, "coupling_order") == 0)
    return coupling_order(exe);
  if (strcmp(check, "base_model") == 0)
    return base_model(exe);
  if (strcmp(check, "bad_arguments") == 0)
    return bad_arguments(exe);
  fprintf(stderr, "usage: %s host_vs_library|coupling_order|base_model|bad_arguments EXE\n", argv[0]);
  return 2;
}
