/* table8.c -- reproduces the paper's Table 8: the weighted product method (eq 16) over the 1-DoF
 * models of Table 7, weights 0.6 (maximum displacement) and 0.4 (maximum deceleration) split over
 * the speeds, every criterion minimised; the method runs on the computed Table 7 of each setting,
 * so the consistent ranking is the one the physics gives. See common/paper.h. */
#include "paper.h"

static const int models[3] = {MRC_MODEL_1DOF_BASE, MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_1DOF_EXTENDED};
static const double paper_w[3][8] = {{0.9716, 0.9713, 0.9709, 0.9707, 0.8751, 0.8758, 0.8767, 0.8771},
                                     {1.0000, 1.0000, 1.0000, 1.0000, 0.8834, 0.8840, 0.8848, 0.8851},
                                     {0.8303, 0.8310, 0.8317, 0.8321, 1.0000, 1.0000, 1.0000, 1.0000}};
static const double paper_score[3] = {0.5241, 0.6116, 0.4775};

int main(int argc, char **argv) {
  return paper_wpm_main(argc, argv, "Table 8: weighted product method over the 1-DoF models of Table 7.",
                        8, 7, "weighted product method over the 1-DoF models (Table 7)", models, 3, paper_w,
                        paper_score);
}
