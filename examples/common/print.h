/* print.h -- a computed table in the three forms a program prints: the report (both settings,
 * paper / computed / relative deviation / flag per cell, notes, deviations above 0.1 % with their
 * causes, counts of reproduced published values), long-format CSV, or the counts alone. */
#ifndef MRC_PAPER_PRINT_H
#define MRC_PAPER_PRINT_H

#include "cli.h"
#include "table.h"

/* Prints the whole table, its CSV rows (a->csv, with the header), or the counts (a->summary). */
void paper_print(const paper_table *t, const paper_args *a);

#endif /* MRC_PAPER_PRINT_H */
