/* deviations.h -- the list, printed under a table, of the values of one setting that deviate from
 * the paper by more than 0.1 %, grouped by cause (published.h says the causes). */
#ifndef MRC_PAPER_DEVIATIONS_H
#define MRC_PAPER_DEVIATIONS_H

#include "table.h"

/* Prints the list for one setting (nothing when no value deviates). */
void paper_print_deviations(const paper_table *t, int setting);

#endif /* MRC_PAPER_DEVIATIONS_H */
