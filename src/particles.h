/* src/particles.h: DEM particle storage (SoA), materials, domain, cell list and Verlet list.
 *
 * The public API of the DEM engine for cases, validation tests and benchmarks:
 *
 *   td_particles_spec spec = td_particles_spec_default();       dt, gravity, box, periodic x/y, skin
 *   td_particles *ps = particles_create(&spec);
 *   int m = particles_add_material(ps, &(td_material){2500, 5e6, 0.3});   density, E, nu
 *   particles_set_pair(ps, m, m, &(td_dem_pair_spec){.restitution = 0.5, .friction = 0.5});
 *   int32_t tag = particles_add(ps, &(td_particle_spec){.position = ..., .radius = 2.5e-3, .material = m});
 *   dem_add_plane(ps, v3(0,0,0), v3(0,0,1), m);                  (dem.h: walls, stepping)
 *   dem_step(ps, 1000, &err);
 *   td_particle_state st; particles_get(ps, tag, &st);
 *   particles_kinetic_energy(ps); particles_contact_count(ps);
 *
 * Identity. Particles are re-sorted in cell order at every neighbour-list rebuild (spatial locality
 * for the pair loop), so an array index is not an identity: `tag` is, as CoMD's gid
 * (src-mpi/linkCells.c). Tags are 0, 1, 2, ... in the order of particles_add and never reused.
 * particles_index(ps, tag) gives the current index (valid until the next step).
 *
 * Neighbour list. A half list of pairs (i < j in the sorted order) whose centre distance is below
 * r_i + r_j + skin, stored as CSR (pair_start[i] .. pair_start[i+1] are the pairs of i, pair_j[]
 * their partners) plus its transpose (the pairs where a particle is the j side), so each particle
 * gathers its pair forces in one fixed order. The list is rebuilt only when some particle has moved
 * more than skin/2 since the last rebuild (the LIGGGHTS `neighbor skin bin` + `delay 0` criterion),
 * so no contact can be missed in between. Tangential history lives in per-pair slots and is carried
 * over rebuilds and re-sorts by the tag pair (STYLE 5: order comes from keys, not from arrival).
 *
 * Periodicity. On a periodic axis, pair separations use the minimum image, which is exact because
 * particles_create refuses a periodic length below 3 cells (a cell >= the largest cut-off).
 * Positions are wrapped into the box at every rebuild; between rebuilds a particle may stand up to
 * skin/2 outside it. particles_get returns the wrapped position.
 *
 * Memory: allocation happens only in particles_add and at rebuild (growth only); stepping between
 * rebuilds allocates nothing.
 */
#ifndef TD_PARTICLES_H
#define TD_PARTICLES_H

#include <stdbool.h>
#include <stdint.h>

#include "core.h"
#include "law_common.h"
#include "dem_pair.h"
#include "dem_wall.h"
#include "law_cohesion.h"
#include "law_hertz.h"
#include "law_rolling.h"
#include "vec3.h"

enum {
    TD_DEM_MATERIAL_MAX = 16,  /* materials per particle system (pair table is MAX^2) */
    TD_DEM_WALL_MAX = 8,       /* walls (each carries a per-particle history slot) */
    TD_DEM_BLOCK = 256,        /* particles per block (partial sums of wall reactions, work unit of
                                  the fused force loop): sums are fixed-order per block, then over
                                  blocks, whatever the thread count (STYLE 5); small enough that
                                  blocks split evenly over 2 threads */
    TD_DEM_CHUNK = 8192,       /* largest automatic chunk (td_particles_spec.chunk 0: about n / 12) */
};

/* Creation data of a particle system. */
typedef struct td_particles_spec {
    double dt;             /* s      time step */
    td_vec3 gravity;       /* m/s^2  */
    td_vec3 lo, hi;        /* m      domain box; on a periodic axis the period is hi - lo; on other
                                     axes it only bounds the cell grid (particles may leave it) */
    bool periodic_x;       /* periodic in x (lo.x .. hi.x) */
    bool periodic_y;       /* periodic in y */
    double skin;           /* m      Verlet skin (LIGGGHTS `neighbor 0.001 bin`: 1 mm) */
    int threads;           /* OpenMP threads for stepping, 0 = OpenMP default */
    int chunk;             /* particles per chunk, the unit of work of the step (0: about n / 12,
                              1024 .. TD_DEM_CHUNK; rounded up to whole blocks). A pair within a chunk adds its force to
                              both particles at once; a pair between chunks goes through a slot.
                              The result depends on the chunk, never on the thread count */
    int ring;              /* partner records per thread of the fused step (src/dem_parallel.h):
                              0 = 2048, else rounded up to a power of two >= 8; partners farther
                              ahead are gathered. Speed only: the result never depends on it */
} td_particles_spec;
td_particles_spec td_particles_spec_default(void);

/* Contact parameters of one pair of materials (particle-particle and particle-wall alike). */
typedef struct td_dem_pair_spec {
    double restitution;       /* 1      coefficient of restitution e, in (0, 1] */
    double friction;          /* 1      Coulomb sliding friction mu */
    double rolling_friction;  /* 1      rolling friction mu_r (EPSD; 0 = none) */
    double rolling_damping;   /* 1      EPSD rolling damping ratio eta_r (Ai et al. 2011 eqs. 11-13;
                                        0 = none, LIGGGHTS epsd2, the default); on particle-particle
                                        and particle-wall contacts */
    double cohesion;          /* J/m^3  SJKR cohesion energy density (0 = none) */
    int damping_mapping;      /* TD_HERTZ_MAPPING_EXACT (0, default: the restitution is e for the
                                 clamped law) or TD_HERTZ_MAPPING_LIGGGHTS (LIGGGHTS' beta(e)) */
    int tangential_cap;       /* TD_TANGENTIAL_CAP_COULOMB (0, default: |F_t| <= mu F_n, a sliding
                                 contact carries mu F_n), _LIGGGHTS (cap on the spring force alone) or
                                 _LAMMPS (gran/hertz/history); kernels/tangential_history.h */
} td_dem_pair_spec;

/* One particle to add. */
typedef struct td_particle_spec {
    td_vec3 position;          /* m      centre */
    td_vec3 velocity;          /* m/s    */
    td_vec3 angular_velocity;  /* rad/s  */
    double radius;             /* m      > 0 */
    int material;              /* index from particles_add_material */
} td_particle_spec;

/* The state of one particle as read back. */
typedef struct td_particle_state {
    int32_t tag;
    td_vec3 position;          /* m      (wrapped into the box on periodic axes) */
    td_vec3 velocity;          /* m/s    */
    td_vec3 angular_velocity;  /* rad/s  */
    td_vec3 force;             /* N      contact force of the last step (gravity not included) */
    td_vec3 torque;            /* N*m    contact torque of the last step, about the centre */
    double radius;             /* m      */
    double mass;               /* kg     */
    int material;
} td_particle_state;

/* A wall: plane, box or cylinder (kernels/dem_wall.h: its current geometry and motion), and what
   the DEM step reports on it. It may move with a world body (dem_world.c). The name says plane
   for history: every wall kind is one of these. */
typedef struct td_dem_plane {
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
    td_dem_mesh_grid mesh_grid;  /*       mesh wall: triangle bins (src/dem_mesh.h); geom.mesh_grid
                                          points here once they are built */
    int32_t *mesh_bins;        /*        mesh wall: mesh_grid's cell_start, then cell_tris (owned) */
    bool mesh_brute;           /*        mesh wall: bins off, every triangle tested (the reference) */
} td_dem_plane;

/* The laws of a material pair as rows of the law table (src/law.c td_laws[], the bodies' table):
   the base law hertz_mindlin (its params in td_particles.hertz), then rolling_epsd and
   cohesion_sjkr when they are on. The kernels run their regrouped constants (coef); the table gives
   the resolution and the critical time of the dt check (particles_check_dt). */
typedef struct td_dem_pair_law {
    int law[3];                    /* td_laws[] rows, in order of application */
    int law_count;                 /* 0: the pair is not set */
    td_rolling_params rolling;     /* rolling_epsd's params (mu_r, eta_r) */
    td_cohesion_params cohesion;   /* cohesion_sjkr's params (k_c) */
} td_dem_pair_law;

/* Tangential history of a pair saved across a rebuild: key = tag_a << 32 | tag_b with tag_a <
   tag_b, history in the a -> b orientation. */
typedef struct td_dem_history_entry {
    uint64_t key;
    double h[3];               /* m    tangential spring */
    double roll[3];            /* N*m  EPSD rolling spring torque on b (law_rolling.h) */
} td_dem_history_entry;

/* Per-kernel timing of dem_step for --profile (seconds, summed over calls). */
typedef struct td_dem_profile {
    double neighbour;          /* s  displacement check, re-sort, cell and Verlet list, history */
    double pairs;              /* s  particle-particle forces into per-pair slots */
    double walls;              /* s  particle-wall forces */
    double gather;             /* s  per-particle fixed-order sum of pair slots */
    double integrate;          /* s  velocity and position update */
} td_dem_profile;

typedef struct td_particles {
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
    double *wall_history[TD_DEM_WALL_MAX]; /* m  per plane: 3 per particle, tangential spring */
    double *wall_roll[TD_DEM_WALL_MAX];    /* N*m per plane: 3 per particle, rolling spring torque */

    /* materials and the per-pair law table ([a * TD_DEM_MATERIAL_MAX + b], symmetric) */
    td_material materials[TD_DEM_MATERIAL_MAX];
    int material_count;
    bool rolling;              /* some material pair has rolling_friction > 0 (the kernels then run
                                  law_rolling.h; otherwise they skip it, same bits as before) */
    bool cohesive;             /* some material pair has cohesion > 0 (with rolling: no batched pair kernel) */
    bool cap_liggghts;         /* some material pair has tangential_cap liggghts (no batched pair kernel:
                                  it has the coulomb and lammps caps only) */
    td_dem_pair_law pair_law[TD_DEM_MATERIAL_MAX * TD_DEM_MATERIAL_MAX];
    /* resolved Hertz-Mindlin params, [a * TD_DEM_MATERIAL_MAX + b] */
    td_hertz_params hertz[TD_DEM_MATERIAL_MAX * TD_DEM_MATERIAL_MAX];
    td_dem_pair_coef coef[TD_DEM_MATERIAL_MAX * TD_DEM_MATERIAL_MAX];  /* the same, regrouped for the pair kernel */

    td_dem_plane planes[TD_DEM_WALL_MAX];
    int plane_count;

    /* Verlet half list (CSR over i) and its transpose (over j) */
    int32_t *pair_start;       /* count + 1 */
    int32_t *pair_j;           /* pair_count */
    int64_t pair_count, pair_capacity;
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
                                  when j may move in the fused step (src/dem_parallel.h) */
    int32_t *block_reach;      /* blocks: 1 + the farthest partner of the block's rows (at least the
                                  block's end): the fused step's walls run that far ahead */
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
    td_dem_history_entry *old; /* old pairs with history, sorted by key (rebuild only) */
    int64_t old_capacity;
    int32_t *scratch_count;    /* count + 1 */

    /* wall partial sums per block: force (3), torque (3) for each plane */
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
    bool profile_kernels;      /* dem_step runs each kernel in its own timed loop (--profile); the
                                  default fuses them into one pass (src/dem_parallel.h; same bits) */
    bool forces_not_needed;    /* the caller of dem_forces_and_move does not read fx .. tz after this
                                  step: the fused step may keep them in per-thread chunk buffers
                                  (dem_step always keeps those of its last step) */
    bool forces_current;       /* fx .. tz hold the forces of the last step */
    double *chunk_force;       /* per thread: the fused step's chunk force buffers (src/dem_parallel.h) */
    size_t chunk_force_size;   /* doubles allocated in chunk_force */
    double *chunk_deferred_f;  /* 6 * capacity: the sums a deferred particle takes along */
    double *chunk_ring;        /* per thread: the fused step's partner records (src/dem_parallel.h) */
    size_t chunk_ring_size;    /* doubles allocated in chunk_ring */
    td_dem_profile profile;
} td_particles;

td_particles *particles_create(const td_particles_spec *spec);
void particles_destroy(td_particles *ps);

/* Adds a material (density kg/m^3, E Pa, nu) and returns its index, or -1 when full or invalid. */
int particles_add_material(td_particles *ps, const td_material *m);
/* Sets the contact parameters between materials a and b (symmetric). Returns TD_ERR_INPUT with a
   message for an unknown material or a parameter out of range. */
td_status particles_set_pair(td_particles *ps, int a, int b, const td_dem_pair_spec *spec, td_error *err);
/* The dt check of the grains (SPEC 2.1), the bodies' rule (law.h law_dt_check): every law of every
   set material pair, through its critical_time in the law table, at the smallest grains of its
   materials (and a grain against each wall's material). TD_ERR_INPUT names the limiting contact
   and the safe step when spec.dt is too large. Call it once the particles are in. */
td_status particles_check_dt(const td_particles *ps, td_error *err);
/* Adds a particle and returns its tag, or -1 with err set for a bad radius or material. */
int32_t particles_add(td_particles *ps, const td_particle_spec *spec, td_error *err);

int particles_count(const td_particles *ps);
/* Current index of tag (-1 if unknown). Valid until the next step re-sorts. */
int particles_index(const td_particles *ps, int32_t tag);
/* Reads the state of particle tag; false if unknown. */
bool particles_get(const td_particles *ps, int32_t tag, td_particle_state *out);
/* Overwrites the velocity and angular velocity of particle tag; false if unknown. */
bool particles_set_velocity(td_particles *ps, int32_t tag, td_vec3 v, td_vec3 w);

/* Translational + rotational kinetic energy (J), summed in fixed order. */
double particles_kinetic_energy(const td_particles *ps);
/* Particle-particle contacts (pairs with overlap > 0) at the last force evaluation. */
int particles_contact_count(const td_particles *ps);
/* Particle-wall contacts at the last force evaluation. */
int particles_wall_contact_count(const td_particles *ps);

/* Neighbour list: rebuild when needed (some particle moved more than skin/2 since the last
   rebuild, or particles were added). Wraps positions, re-sorts by cell, builds the half list and
   carries the history over by tag pair. Called by dem_step; exposed for tests and benchmarks. */
void particles_update_neighbours(td_particles *ps);
/* Forces a rebuild now (tests: history must survive it). */
/* Particles per chunk, as fixed by the last rebuild (spec.chunk rounded up to whole blocks, or
   about n / 12 within 1024 .. TD_DEM_CHUNK). */
int particles_chunk(const td_particles *ps);
void particles_rebuild(td_particles *ps);

/* Bytes held by the system (arrays, lists, scratch) for the memory-per-particle figure. */
size_t particles_memory_bytes(const td_particles *ps);

#endif
