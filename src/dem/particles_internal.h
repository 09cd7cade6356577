/* src/dem/particles_internal.h: the layout of a particle system (particles.h is its API). Included by
 * the DEM engine's own files only: particles*.c (storage and materials; neighbour cells, Verlet
 * lists and history carry-over; chunks), dem.c, dem_world.c, dem_mesh.c, and by tests (as Box2D's
 * tests include src/ headers). Everything else goes through particles.h and dem.h.
 *
 * The files of the module, each one concern:
 *   particles.c            storage: SoA arrays, growth, add, read back, energy, memory
 *   particles_material.c   materials and material pairs through the law table, the grains' dt check
 *   particles_neighbour.c  the rebuild: wrap, cell grid and sort, Verlet half list, history by tag pair
 *   particles_chunk.c      chunks: their size, the slots of the pairs between chunks (the transpose),
 *                          first rows and block reach for the fused step
 */
#ifndef TD_PARTICLES_INTERNAL_H
#define TD_PARTICLES_INTERNAL_H

#include <math.h>

#include "dem_body_wall.h"
#include "dem_pair.h"
#include "dem_wall.h"
#include "particles.h"

/* A wall of any kind: plane, box, cylinder or triangle mesh (kernels/dem_wall.h: its current
   geometry and motion), and what the DEM step reports on it. It may move with a world body
   (dem_world.c). */
typedef struct td_dem_wall {
    td_dem_wall_geom geom;     /* kind, normal, offset, origin, axes, size, velocities, material */
    int body;                  /* world body the wall moves with, -1 = none */
    td_vec3 local_normal;      /* 1      plane normal in the body frame, when body >= 0 */
    td_vec3 local_origin;      /* m      origin in the body frame, when body >= 0 */
    td_mat3 local_rot;         /* 1      box/cylinder axes in the body frame, when body >= 0 */
    td_vec3 force;             /* N      force of the particles on the wall, last step */
    td_vec3 torque;            /* N*m    torque of the particles about geom.origin, last step */
    td_vec3 *mesh_local;       /* m      mesh wall: vertices in the wall frame (owned) */
    td_vec3 *mesh_world;       /* m      mesh wall: the same at the current pose (geom points here) */
    int32_t *mesh_triangles;   /*        mesh wall: 3 vertex indices per triangle (owned) */
    int mesh_vertex_count;
    td_dem_mesh_grid mesh_grid;  /*       mesh wall: triangle bins (src/dem/dem_mesh.h); geom.mesh_grid
                                          points here once they are built */
    int32_t *mesh_bins;        /*        mesh wall: mesh_grid's cell_start, then cell_tris (owned) */
    bool mesh_brute;           /*        mesh wall: bins off, every triangle tested (the reference) */
} td_dem_wall;

/* The laws of a material pair as rows of the law table (src/mb/law.c td_laws[], the bodies' table):
   the base law hertz_mindlin (its params in td_particles.hertz), then rolling_epsd and
   cohesion_sjkr when they are on. The kernels run their regrouped constants (coef); the table gives
   the resolution and the critical time of the dt check (particles_check_dt). */
typedef struct td_dem_pair_law {
    int law[3];                    /* td_laws[] rows, in order of application */
    int law_count;                 /* 0: the pair is not set */
    td_rolling_params rolling;     /* rolling_epsd's params (mu_r, eta_r) */
    td_cohesion_params cohesion;   /* cohesion_sjkr's params (k_c) */
} td_dem_pair_law;

/* Threads that build the neighbour list at most (particles_neighbour.c, step 5). */
enum { TD_DEM_LIST_THREADS = 64 };

struct td_particles {
    td_particles_spec spec;
    int count, capacity;

    /* hot per-particle state, SoA, in the current (cell-sorted) order */
    double *x, *y, *z;         /* m      */
    double *vx, *vy, *vz;      /* m/s    */
    double *wx, *wy, *wz;      /* rad/s  */
    double *fx, *fy, *fz;      /* N      */
    double *tx, *ty, *tz;      /* N*m    */
    double *radius;            /* m      */
    double *inv_mass;          /* 1/kg   */
    double *inv_inertia;       /* 1/(kg*m^2)  solid sphere: 5 / (2 m r^2) */
    int32_t *material;
    int32_t *tag;              /* identity (see header) */
    int32_t *index_of_tag;     /* tag -> current index */
    double *x0, *y0, *z0;      /* m      positions at the last rebuild (skin criterion) */
    double *wall_history[TD_DEM_WALL_MAX]; /* m  per wall: 3 per particle, tangential spring */
    double *wall_roll[TD_DEM_WALL_MAX];    /* N*m per wall: 3 per particle, rolling spring torque */

    /* materials and the per-pair law table ([a * TD_DEM_MATERIAL_MAX + b], symmetric) */
    td_material materials[TD_DEM_MATERIAL_MAX];
    int material_count;
    bool rolling;              /* some material pair has rolling_friction > 0 (the kernels then run
                                  law_rolling.h; otherwise they skip it, same bits as before) */
    bool cohesive;             /* some material pair has cohesion > 0 (with rolling: no batched pair kernel) */
    td_dem_pair_law pair_law[TD_DEM_MATERIAL_MAX * TD_DEM_MATERIAL_MAX];
    /* resolved Hertz-Mindlin params, [a * TD_DEM_MATERIAL_MAX + b] */
    td_hertz_params hertz[TD_DEM_MATERIAL_MAX * TD_DEM_MATERIAL_MAX];
    td_dem_pair_coef coef[TD_DEM_MATERIAL_MAX * TD_DEM_MATERIAL_MAX];  /* the same, regrouped for the pair kernel */

    td_dem_wall walls[TD_DEM_WALL_MAX];
    int wall_count;

    /* body walls (src/dem/dem_body.c, kernels/dem_body_wall.h): the shapes of world bodies, any
       number, with TD_DEM_BODY_SLOTS contact slots per particle and per-block candidate lists */
    td_dem_wall *body_walls;   /* body_wall_count (geom, body, local pose, reaction, mesh data) */
    int body_wall_count, body_wall_capacity;
    td_dem_wall_geom *body_geom;   /* body_wall_count: the kernels' copy of the geometry this step */
    double *body_wall_box;     /* 6 per body wall: its AABB inflated by the reach, this step */
    int32_t *body_near;        /* body walls that meet the box of all blocks, this step (scratch) */
    int32_t *body_near_images; /* per near wall: bit 3 ix + iy for the image shifted by (0, +L, -L)[ix]
                                  along x and [iy] along y that may meet a block (bit 0: itself) */
    int32_t *slot_wall;        /* TD_DEM_BODY_SLOTS per particle (capacity): wall id, -1 free; NULL
                                  until a body wall is added */
    double *slot_h;            /* m   3 per slot: tangential spring */
    double *slot_roll;         /* N*m 3 per slot: rolling spring torque (NULL unless some pair rolls) */
    double *body_block_box;    /* 6 per block: lo, hi of the block's x0 (valid until the next rebuild) */
    int64_t body_block_rebuild;/* ps->rebuilds when body_block_box was made (-1: never) */
    int32_t *body_block_start; /* blocks + 1: candidate walls per block (CSR) */
    int32_t *body_block_wall;  /* candidates, ascending wall id within a block */
    double *body_block_sum;    /* 6 per candidate: the block's reaction on the wall */
    double *body_block_shift;  /* m 3 per candidate: the periodic image it stands for (a shift of the wall) */
    int64_t body_block_capacity;  /* candidates allocated */
    uint8_t *body_block_live;  /* per block: some slot in use */
    int32_t *body_block_overflow; /* per block: contacts without a free slot, last step */
    int body_blocks;           /* blocks the per-block arrays hold */
    int body_overflow;         /* contacts without a free slot at the last step (fresh springs) */
    int body_candidates;       /* block-wall candidates at the last step (the culling's result) */

    /* Verlet half list (CSR over i) and its transpose (over j) */
    int32_t *pair_start;       /* count + 1 */
    int32_t *pair_j;           /* pair_count */
    int64_t pair_count, pair_capacity;  /* capacity: of pair_j, pair_history, pair_roll */
    int64_t touch_capacity;    /* of pair_slot, pair_touch */
    int list_count;            /* particles when the list was built (particles_add invalidates it) */
    int32_t *rev_start;        /* count + 1: pairs between chunks where the particle is the j side */
    int32_t *rev_pair;         /* cross_count: their pair indices, ascending */
    double *pair_history;      /* m   3 per pair: tangential spring, in the (i -> j) orientation */
    double *pair_roll;         /* N*m 3 per pair: EPSD rolling spring torque on j (NULL until some
                                         material pair rolls) */
    double *pair_force;        /* 6 per slot: force on j (N), then n x F (N) for its torque; slots of
                                  the pairs between chunks only, in the transpose order (the gather
                                  streams) */
    double *slot_couple;       /* N*m 3 per slot: the rolling couple on j of a pair between chunks
                                  (NULL until some material pair rolls) */
    int32_t *pair_slot;        /* pair_count: the pair's slot in pair_force (its place in rev_pair),
                                  -1 for a pair within a chunk (added to both particles directly) */
    int32_t *pair_first;       /* count: the first row that pairs with particle j (j itself when none):
                                  when j may move in the fused step (src/dem/dem_parallel.h) */
    int32_t *block_reach;      /* blocks: 1 + the farthest partner of the block's rows (at least the
                                  block's end): the fused step's walls run that far ahead */
    int32_t *block_first;      /* blocks: the least pair_first of the block's particles (the fused
                                  step moves a block in one loop when it lies in the block's chunk) */
    int32_t *chunk_claim;      /* chunks: work claims of the fused step */
    int32_t *chunk_done;       /* chunks: rows done (the fused step) */
    int32_t *chunk_deferred;   /* count: per chunk, the particles the fused step moves late */
    int32_t *chunk_deferred_count;  /* chunks */
    int chunk_capacity;
    int chunk_size;            /* particles per chunk at the last rebuild */
    int64_t cross_count;       /* pairs between chunks (they have slots) */
    int64_t slot_capacity;
    uint8_t *pair_touch;       /* 1 per pair: in contact at the last step (or slot not yet written) */

    /* cell grid */
    int cells[3];
    int cell_order[3];         /* axes from the slowest to the fastest of the cell index */
    double cell_size[3];       /* m */
    int32_t *cell_start;       /* cells + 1 */
    int cell_capacity;
    double cutoff;             /* m   2 r_max + skin */
    double r_max;              /* m   */

    /* rebuild scratch (grown at rebuild only) */
    int32_t *scratch_cell, *scratch_order;
    double *scratch_d;         /* capacity: permutation buffer */
    void *d_slab;              /* the allocation that holds every double array above and scratch_d */
    int32_t *scratch_i;        /* capacity */
    double *scratch_d3;        /* 3 * capacity */
    int scratch_capacity;
    /* the list before the rebuild, swapped with the current one at each rebuild: its rows carry
       the springs over to the new pairs (particles_neighbour.c, step 7) */
    int32_t *prev_start;       /* capacity + 1 */
    int32_t *prev_j;
    double *prev_history, *prev_roll;
    int64_t prev_capacity;     /* pairs allocated in prev_j, prev_history, prev_roll */
    int prev_count;            /* rows of the previous list (0: none) */
    int32_t *list_buf[TD_DEM_LIST_THREADS];  /* per thread: its range's partners while the list is built */
    int64_t list_buf_capacity[TD_DEM_LIST_THREADS];
    int32_t *scratch_count;    /* count + 1 */

    /* wall partial sums per block: force (3), torque (3) for each wall */
    double *block_wall;
    int block_capacity;

    int64_t step;
    int64_t rebuilds;
    int contacts;              /* particle-particle pairs in contact at the last step */
    int wall_contacts;         /* particle-wall contacts at the last step */
    bool needs_rebuild;
    double moved2;             /* m^2  largest squared displacement since the rebuild, when has_moved2 */
    bool has_moved2;           /* set by the fused step, used and cleared by the next update; code that
                                  moves particles outside dem_step sets needs_rebuild instead */
    bool checks_bounds;        /* dem_check_at also bounds speed, position and overlaps (dem.h
                                  dem_set_fault_checks), not only finiteness */
    bool profile_kernels;      /* dem_step runs each kernel in its own timed loop (--profile); the
                                  default fuses them into one pass (src/dem/dem_parallel.h; same bits) */
    bool forces_not_needed;    /* the caller of dem_forces_and_move does not read fx .. tz after this
                                  step: the fused step may keep them in per-thread chunk buffers
                                  (dem_step always keeps those of its last step) */
    bool forces_current;       /* fx .. tz hold the forces of the last step */
    double *chunk_force;       /* per thread: the fused step's chunk force buffers (src/dem/dem_parallel.h) */
    size_t chunk_force_size;   /* doubles allocated in chunk_force */
    double *chunk_deferred_f;  /* 6 * capacity: the sums a deferred particle takes along */
    double *chunk_ring;        /* per thread: the fused step's partner records (src/dem/dem_parallel.h) */
    size_t chunk_ring_size;    /* doubles allocated in chunk_ring */
    td_dem_profile profile;
};

/* particles.c: every per-particle double array, so that growth and permutation cannot forget one
   (the forces and torques are permuted too: they are reported until the next step overwrites
   them), and the int arrays. */
enum { TD_DEM_D_ARRAYS = 21, TD_DEM_I_ARRAYS = 2 };
void particles_double_arrays(td_particles *ps, double **out[TD_DEM_D_ARRAYS]);
void particles_int_arrays(td_particles *ps, int32_t **out[TD_DEM_I_ARRAYS]);
/* Wrapped coordinate on a periodic axis [lo, lo + len) (inline: the rebuild wraps every particle). */
static inline double particles_wrap(double x, double lo, double len)
{
    double w = x - len * floor((x - lo) / len);
    if (w >= lo + len) w -= len;  /* rounding of the floor for x just below lo */
    if (w < lo) w = lo;
    return w;
}
/* Cells along an axis of length len for a cut-off: at least 1; periodic axes need 3 so that the
   27-cell stencil visits no cell twice and the minimum image is the only image in reach. */
int particles_cells_along(double len, double cutoff);

/* particles_neighbour.c: room for total pairs in the pair arrays (grown by 1/8 more, never shrunk). */
void particles_reserve_pairs(td_particles *ps, int64_t total);

/* particles_chunk.c: the chunk for n particles (the spec's, or about n / 12 within [4, 32]
   blocks); then, at a rebuild after the half list, the chunks' scratch, the transpose of the pairs
   between chunks (their slots), each particle's first partner row and each block's reach. */
int particles_chunk_for(const td_particles *ps, int n);
void particles_build_chunks(td_particles *ps);

/* particles.c: the body-wall slots exist (capacity particles, all free) and, when some pair rolls,
   their rolling springs; called when a body wall is added and before each step with body walls. */
void particles_body_slots(td_particles *ps);

#endif
