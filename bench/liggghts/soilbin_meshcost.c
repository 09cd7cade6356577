/* bench/liggghts/soilbin_meshcost.c: cost of the DEM wall stage per particle-step with the blade mesh,
 * bins on (1), off (0, every triangle tested) or no blade (2); docs/dem-mesh-walls.md. Not part of
 * the library; build and run from the repository root:
 *   cc -std=c11 -O2 -fopenmp -D_DEFAULT_SOURCE -Isrc -Ikernels bench/liggghts/soilbin_meshcost.c build/libtrackdem.a \
 *      -lfcl -lccd -lcjson -lgsl -lgslcblas -lklu -lamd -lcolamd -lbtf -lsuitesparseconfig -lm -lstdc++ \
 *      $(mpicc --showme:link 2>/dev/null) -o /tmp/meshcost && /tmp/meshcost 1 1000 */
#include <stdio.h>
#include <stdlib.h>
#include "dem/dem.h"
#include "dem/dem_mesh.h"
#include "dem/particles.h"
#include "mb/mesh.h"
#include "quat.h"
int main(int argc, char **argv)
{
    int bins = atoi(argv[1]), steps = atoi(argv[2]);
    td_error err = {0};
    td_mesh blade;
    if (mesh_read("meshes/blade.stl", 1.0, &blade, &err) != TD_OK) { puts(err.msg); return 1; }
    td_particles_spec s = td_particles_spec_default();
    s.lo = v3(0, 0, 0); s.hi = v3(0.25, 0.1, 0.3); s.periodic_y = true; s.gravity = v3(0, 0, -9.81); s.dt = 2e-5; s.threads = 1;
    td_particles *ps = particles_create(&s);
    int m = particles_add_material(ps, &(td_material){2500, 5e6, 0.3});
    particles_set_pair(ps, m, m, &(td_dem_pair_spec){.restitution = 0.5, .friction = 0.5}, &err);
    int n = 0;
    for (int k = 0; k < 8; ++k) for (int j = 0; j < 16; ++j) for (int i = 0; i < 41; ++i) {
        td_vec3 x = v3(0.003 + 0.006 * i, 0.003 + 0.00625 * j, 0.003 + 0.006 * k);
        if (x.x > 0.0355 && x.x < 0.0395) continue;  /* room for the blade */
        particles_add(ps, &(td_particle_spec){.position = x, .radius = 2.5e-3, .material = m}, &err); ++n;
    }
    dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), m, &err);
    dem_add_plane(ps, v3(0, 0, 0), v3(1, 0, 0), m, &err);
    dem_add_plane(ps, v3(0.25, 0, 0), v3(-1, 0, 0), m, &err);
    if (bins < 2) {
    int w = dem_add_mesh(ps, &blade, v3(0.0375, 0, 0.025), quat_identity(), m, &err);
    dem_mesh_set_binning(ps, w, bins);
    dem_set_wall_motion(ps, w, v3(0.0375, 0, 0.025), v3(0.05, 0, 0), v3(0, 0, 0));
    }
    dem_set_profile_kernels(ps, true);
    dem_step(ps, 50, &err);
    dem_profile_reset(ps);
    dem_step(ps, steps, &err);
    double ps_ = (double)n * steps;
    printf("bins=%d n=%d steps=%d walls %.1f ns/particle-step (4 walls: 3 planes + blade), pairs %.1f ns, wall contacts %d\n", bins, n, steps,
           1e9 * dem_profile(ps)->walls / ps_, 1e9 * dem_profile(ps)->pairs / ps_, particles_wall_contact_count(ps));
    particles_destroy(ps); mesh_free(&blade);
    return 0;
}
