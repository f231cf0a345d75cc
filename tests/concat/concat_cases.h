/* concat_cases.h - the paper's concatenation examples (Figs. 8-11, 17, 18e, 20, 21) built with the
 * fs_concat builder, shared by the ctest tests and the many-seed bench. */
#ifndef CONCAT_CASES_H
#define CONCAT_CASES_H
#include "fs_concat.h"

typedef struct concat_case {
    const char *name;
    const char *figure;
    int m;
    fs_concat_problem *(*build)(void);
    /* what the paper reports (or what we require): largest dimension, most joints, expected status */
    int paper_dim;    /* 0 = not reported */
    int paper_joints; /* -1 = not reported */
    int max_dim;      /* tests assert final n <= max_dim (our 20-seed result, at most the paper's) */
    int max_joints;   /* tests assert joints <= max_joints (likewise) */
    fs_concat_outcome expect;
} concat_case;

extern const concat_case concat_cases[];
extern const int concat_ncases;
const concat_case *concat_case_find(const char *name);

/* Independent check of "nothing interpenetrates", not using the solver's contact model (shrunk
 * neighbours, forced-contact pairs): every body is eroded by rel times its smallest extent and
 * no two eroded bodies may meet (GJK distance > 0), neighbours and joints included. Touching
 * along a shared boundary passes; a crossing deeper than the erosion in both bodies fails. Box
 * bodies (2^m vertices on their bounding box) are eroded along their axes, other 3-bodies (pieces
 * of oblique cuts) by moving their hull's facet planes inwards; other bodies are counted in
 * *skipped. Returns the number of overlapping pairs; the first is named
 * in msg. */
int concat_case_overlaps(const fs_concat_problem *p, const fs_concat_result *r, double rel, int *skipped,
                         char *msg, size_t msg_size);
#endif
