/* kernels/manifold_box.c: whether two boxes are apart, by separating axes (Gottschalk, Lin and
 * Manocha 1996, "OBBTree"): the 3 + 3 face normals and the 9 edge-edge cross products. Box-box
 * pairs have no analytic manifold here (FCL gives their points); on a track most of them are the
 * neighbouring shoes' plates and grousers, listed by the broadphase and never touching, so this
 * test is run first and FCL only where it cannot show a gap.
 *
 * Conservative by construction: every |R_ij| is taken plus BOX_SAT_EPS, which widens both
 * projections, so near-parallel edges (a cross product near zero, where rounding could fake a
 * gap) never show one. A pair reported apart has a positive gap along some axis, so it has no
 * contact of positive depth, which is all that pair_fcl keeps.
 */
#include "manifold.h"

#include "mat3.h"
#include "quat.h"

#define BOX_SAT_EPS 1e-9

bool box_box_apart(td_pose a, td_vec3 ha, td_pose b, td_vec3 hb)
{
    /* b in a's frame: R = A^T B, t = A^T (pb - pa) */
    td_mat3 A = quat_to_mat3(a.q), B = quat_to_mat3(b.q);
    td_mat3 R = m3_mul(m3_transpose(A), B);
    td_vec3 t = m3_tmul_v(A, v3_sub(b.p, a.p));
    const double ea[3] = {ha.x, ha.y, ha.z}, eb[3] = {hb.x, hb.y, hb.z}, tv[3] = {t.x, t.y, t.z};
    double Ab[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Ab[i][j] = fabs(R.m[i][j]) + BOX_SAT_EPS;
    /* a's faces */
    for (int i = 0; i < 3; ++i)
        if (fabs(tv[i]) > ea[i] + eb[0] * Ab[i][0] + eb[1] * Ab[i][1] + eb[2] * Ab[i][2]) return true;
    /* b's faces */
    for (int j = 0; j < 3; ++j) {
        double tb = tv[0] * R.m[0][j] + tv[1] * R.m[1][j] + tv[2] * R.m[2][j];
        if (fabs(tb) > eb[j] + ea[0] * Ab[0][j] + ea[1] * Ab[1][j] + ea[2] * Ab[2][j]) return true;
    }
    /* edge a_i x edge b_j */
    for (int i = 0; i < 3; ++i) {
        int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        for (int j = 0; j < 3; ++j) {
            int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            double ra = ea[i1] * Ab[i2][j] + ea[i2] * Ab[i1][j];
            double rb = eb[j1] * Ab[i][j2] + eb[j2] * Ab[i][j1];
            double d = tv[i2] * R.m[i1][j] - tv[i1] * R.m[i2][j];
            if (fabs(d) > ra + rb) return true;
        }
    }
    return false;
}
