/* fs_light_tree.h - the light tree of a polytope (docs/lighting.md "The light tree"): a binary tree
 * over the light-ray paths of one polytope, lightcuts-style. Each node bounds its paths' unfolded
 * lights (a box of positions), their power (sum of intensity x brightest colour channel), their
 * least falloff, and the region of the polytope they can light (a box holding every path's cone
 * over its window, clipped to the polytope). From these, fs_light_tree_bound gives at a point an
 * upper bound of the summed unshadowed Phong weight (r + g + b) of the node's paths, which
 *  - is 0 only where none of them can light the point (facing, budget, lit region), and
 *  - is at least the sum of its children's bounds (a parent's box holds its children's boxes),
 * so a pixel can refine a small cut of the tree and sample one path per unrefined node with a
 * probability proportional to the bounds on the way down: unbiased, with each node's estimate in
 * [0, bound] (the stated error bound; tests/light/test_light_tree.c checks both properties against
 * the CPU shadow ray). Plain CPU data; engine/gpu packs it as fs_gpu_light_node. */
#ifndef FS_LIGHT_TREE_H
#define FS_LIGHT_TREE_H

#include "fs_light.h"

/* child[i] >= 0: an internal node (index into the polytope's node array); child[i] < 0: the leaf
 * path slot -child[i] - 1 of the polytope's range (lp->paths[lp->poly_first[poly] + slot]). */
typedef struct fs_light_tree_node {
    double lo[3], hi[3];   /* box of the unfolded lights */
    double rlo[3], rhi[3]; /* box of the points the paths can light (with a float margin) */
    double power;          /* sum over the paths of intensity x max(color) */
    double falloff;        /* the least falloff of the paths' lights */
    int child[2];
} fs_light_tree_node;

/* The tree of polytope poly: count - 1 internal nodes for its count = lp->poly_count[poly] >= 2
 * paths, node 0 the root, written to nodes (the caller's array of count - 1). Also the per-path
 * leaf data (lit region box, power, falloff) when leaf is not NULL (count entries; child unused).
 * Returns FS_OK, FS_ERR_NOMEM. */
fs_status fs_light_tree_build(const fs_world *w, const fs_light_paths *lp, int poly, fs_light_tree_node *nodes,
                              fs_light_tree_node *leaf, fs_error *err);

/* The bound of a node (or leaf) at the point so with unit normal nrm, for a material whose diffuse
 * channels sum to kd and specular channels sum to ks, within the distance budget max_distance:
 * power x 1 / (1 + falloff dmin^2) x (kd cos_max + ks), dmin the distance from so to the light box
 * and cos_max a bound of N.L over it; 0 outside the lit region, beyond the budget or facing away. */
double fs_light_tree_bound(const fs_light_tree_node *n, const double so[3], const double nrm[3], double kd, double ks,
                           double max_distance);

#endif
