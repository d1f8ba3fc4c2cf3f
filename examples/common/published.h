/* published.h -- the rules about the paper's published values: which of them rest on an error of
 * the paper (the notes E, N, D of table.h), when a computed value reproduces a published one, and
 * why a value that does not deviates. */
#ifndef MRC_PAPER_PUBLISHED_H
#define MRC_PAPER_PUBLISHED_H

#include <stddef.h>

#include "table.h"

/* The as_published note of a cell (NULL if none), by the rules of the paper's digest. */
const paper_note *paper_published_note(int table, int model, int quantity);
/* The note of a value computed from published values that rest on errors of the paper. */
extern const paper_note paper_note_derived;

/* Published values reproduced: |computed - paper| <= half a unit of the sig-th significant digit. */
int paper_reproduced(const paper_cell *c, int setting);
double paper_deviation(const paper_cell *c, int setting); /* relative, NAN without a paper value */
/* 1 when the cell's value in a setting is a peak that comes after the paper's horizon. */
int paper_peak_after_horizon(const paper_cell *c, int setting);
/* Why a cell deviates from the paper in a setting: static text, or text written into buf (n
 * bytes); "not explained" when no rule explains it. */
const char *paper_deviation_cause(const paper_cell *c, int setting, char *buf, size_t n);

#endif /* MRC_PAPER_PUBLISHED_H */
