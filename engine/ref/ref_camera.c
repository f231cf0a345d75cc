/* ref_camera.c - the camera basis in R^n (Section 3.2, Appendix A) and primary rays as
 * docs/shading.md specifies them. */
#include <math.h>
#include <string.h>

#include "ref_local.h"

fs_status fs_ref_camera_setup(const fs_ref_scene *s, const fs_camera *cam, fs_ref_camera *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    const fs_world *w = s->w;
    int n = s->n, m = s->m;
    if (cam->polytope < 0 || cam->polytope >= w->npolytopes)
        return fs_error_set(err, FS_ERR_VALUE, "reference camera: polytope %d out of range", cam->polytope);
    fs_camera c = *cam;
    fs_camera_orthonormalize(&c, m);
    int p = c.polytope;
    out->m = m;
    out->n = n;
    out->poly = p;
    out->fov_deg = c.fov_deg;
    out->origin = fs_pose_point(w, p, c.pos);
    out->view = fs_vnormalize(n, fs_pose_dir(w, p, c.view));

    /* left by eq. 7 (the Hodge star of the wedge of n-1 vectors; fs_vcross: d.x = det[x; v_1; ...]).
     * m = 3: cross(up, view, normals...), the argument order of Section 3.2. In the pose frame F
     * (tangents, then normals) the determinant det[x; up; view; N_1..N_k] is det F times the 3x3
     * det[x'; up'; view'] of the local components, i.e. x'.(up' x view'): the result is det F times
     * the pose image of the local left = up x view.
     * m = 2: cross(normals..., view), Section 3.1's "normal x view" for n = 3. Moving view past the k
     * normals to the front costs (-1)^k, and det[x'; view'] = x1 v2 - x2 v1 is the negative of the
     * local left = (0,0,1) x view = (-v2, v1): the result is det F (-1)^(k+1) times the pose image of
     * the local left. The sign below undoes these factors; it is then checked numerically. */
    fs_vec args[FS_NMAX];
    int na = 0;
    double detf = fs_mdet(n, &w->polytopes[p].pose.frame);
    double sign = detf < 0 ? -1.0 : 1.0;
    if (m == 3) {
        out->up = fs_vnormalize(n, fs_pose_dir(w, p, c.up));
        args[na++] = out->up;
        args[na++] = out->view;
        for (int j = 0; j < s->k; j++) args[na++] = s->polys[p].nrm[j];
    } else {
        out->up = fs_vzero();
        for (int j = 0; j < s->k; j++) args[na++] = s->polys[p].nrm[j];
        args[na++] = out->view;
        if (s->k % 2 == 0) sign = -sign;
    }
    out->left_sign = sign;
    out->left = fs_vscale(n, fs_vnormalize(n, fs_vcross(n, args)), sign);

    /* The agreement with the local convention (what the GPU tracer uses) must hold exactly. */
    double ll[3];
    fs_camera_left(&c, ll);
    fs_vec lp = fs_vnormalize(n, fs_pose_dir(w, p, ll));
    double dev = fs_vdist(n, lp, out->left);
    if (!(dev < 1e-6))
        return fs_error_set(err, FS_ERR_INTERNAL,
                            "reference camera: eq. 7 left disagrees with the pose image of the local left by %g", dev);
    return FS_OK;
}

fs_vec fs_ref_camera_ray(const fs_ref_camera *c, int width, int height, double px, double py)
{
    /* Appendix A: the pixel's camera-space coordinates linearly combine the n-D basis vectors.
     * Numbers as docs/shading.md: u = 2 (i + 0.5) / W - 1, v = 1 - 2 (j + 0.5) / H; px, py are the
     * image coordinates (i + 0.5, j + 0.5 at pixel centres), the convention of fs_camera_ray. */
    int n = c->n;
    double u = 2.0 * px / width - 1.0;
    double v = 1.0 - 2.0 * py / height;
    double half = 0.5 * c->fov_deg * (REF_PI / 180.0);
    fs_vec d;
    if (c->m == 3) {
        double ty = tan(half), tx = ty * width / height;
        d = fs_vmad(n, c->view, c->left, -u * tx);
        d = fs_vmad(n, d, c->up, v * ty);
    } else {
        double tx = tan(half);
        d = fs_vmad(n, c->view, c->left, -u * tx);
    }
    return fs_vnormalize(n, d);
}
