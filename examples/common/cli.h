/* cli.h -- the command line every table and figure program shares: --csv, --summary, --speeds
 * LIST, --voltages LIST, --help, and (fig_data) one output folder. */
#ifndef MRC_PAPER_CLI_H
#define MRC_PAPER_CLI_H

#include <stddef.h>

#define PAPER_MAX_LIST 16 /* most speeds or voltages one program takes */

typedef struct paper_args {
  int csv;
  int summary; /* --summary: only the counts of reproduced published values, as CSV */
  size_t n_speeds, n_volts;
  double speeds[PAPER_MAX_LIST]; /* km/h */
  double volts[PAPER_MAX_LIST];  /* V */
  int paper_conditions;          /* 1 when neither list was given: the paper's own conditions */
  const char *out_dir;           /* first positional argument (fig_data only), else NULL */
} paper_args;

/* Parses --csv, --summary, --speeds LIST, --voltages LIST, --help (and, when want_dir, one folder
 * instead of --csv and --summary); speeds and volts are the defaults. Returns -1 to go on, or the
 * exit status: 0 after --help, 2 after a bad argument (usage on stderr). */
int paper_parse_args(int argc, char **argv, const char *about, const double *speeds, size_t n_speeds,
                     const double *volts, size_t n_volts, int want_dir, paper_args *a);

#endif /* MRC_PAPER_CLI_H */
