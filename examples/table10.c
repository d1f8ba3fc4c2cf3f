/* table10.c -- reproduces the paper's Table 10: the weighted product method (eq 16) over the
 * 2-DoF models of Table 9 (occupant cabin), weights 0.6 (maximum displacement) and 0.4 (maximum
 * deceleration) split over the speeds, every criterion minimised, on the computed Table 9 of each
 * setting. See common/paper.h. */
#include "paper.h"

static const int models[5] = {MRC_MODEL_2DOF_BASE, MRC_MODEL_2DOF_INTEGRATED_M1, MRC_MODEL_2DOF_EXTENDED_M1,
                              MRC_MODEL_2DOF_INTEGRATED_M2, MRC_MODEL_2DOF_EXTENDED_M2};
static const double paper_w[5][8] = {{0.9818, 0.9821, 0.9824, 0.9826, 0.9027, 0.9020, 0.9013, 0.9009},
                                     {1.0000, 1.0000, 1.0000, 1.0000, 0.8905, 0.8900, 0.8894, 0.8891},
                                     {0.8629, 0.8626, 0.8624, 0.8622, 1.0000, 1.0000, 1.0000, 1.0000},
                                     {0.9989, 0.9986, 0.9983, 0.9981, 0.8914, 0.8910, 0.8905, 0.8903},
                                     {0.9148, 0.9137, 0.9125, 0.9119, 0.8859, 0.8852, 0.8845, 0.8841}};
static const double paper_score[5] = {0.6153, 0.6267, 0.5534, 0.6259, 0.4265};

int main(int argc, char **argv) {
  return paper_wpm_main(argc, argv, "Table 10: weighted product method over the 2-DoF models of Table 9.",
                        10, 9, "weighted product method over the 2-DoF models (Table 9)", models, 5, paper_w,
                        paper_score);
}
