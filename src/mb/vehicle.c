/* src/mb/vehicle.c: chassis plus track systems (vehicle.h).
 *
 * The vehicle frame is placed first (by position, or by the drop: the weeder paper starts its
 * machine with the track's lower surface 50 mm above the ground and lets it fall, §3.3), then the
 * chassis body at its centre of mass in that frame, then each track hung on the chassis.
 *
 * Run in a world by tests/test_vehicle.c and tests/test_vehicle_physics.c, and by the weeder and
 * harvester cases.
 */
#include "vehicle.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mesh.h"  /* world.h on main names struct td_mesh before declaring it */
#include "world.h"

td_vehicle_spec td_vehicle_spec_default(void)
{
    td_vehicle_spec s;
    memset(&s, 0, sizeof s);
    snprintf(s.name, sizeof s.name, "vehicle");
    s.track_count = 0;
    return s;
}

void vehicle_ids_free(td_vehicle_ids *ids)
{
    for (int i = 0; i < ids->track_count; ++i) track_ids_free(&ids->tracks[i]);
    ids->track_count = 0;
}

/* Whether track t is the mirror of track 0 (a case's "mirror": built from the same JSON object). */
static bool vehicle_is_mirror(const td_vehicle_spec *s, int t)
{
    const td_track_spec *a = &s->tracks[0], *b = &s->tracks[t];
    if (t == 0 || a->y != -b->y || a->wheel_count != b->wheel_count) return false;
    for (int i = 0; i < a->wheel_count; ++i)
        if (a->wheels[i].x != b->wheels[i].x || a->wheels[i].z != b->wheels[i].z ||
            a->wheels[i].radius != b->wheels[i].radius)
            return false;
    return memcmp(&a->shoe, &b->shoe, sizeof a->shoe) == 0;
}

/* The JSON path of track t in its case ("vehicle.tracks[0]"); a mirrored track is named by the
   object it was built from, so the message points at what to edit. */
static void vehicle_track_path(const td_vehicle_spec *s, int t, const char *field, char *out, size_t size)
{
    if (s->track_count == 2 && vehicle_is_mirror(s, 1))
        snprintf(out, size, "vehicle.tracks[0]%s%s (mirrored as '%s')", field[0] ? "." : "", field,
                 s->tracks[1].name);
    else
        snprintf(out, size, "vehicle.tracks[%d]%s%s", t, field[0] ? "." : "", field);
}

/* A track's error, prefixed with the track's JSON path. */
static td_status vehicle_track_error(const td_vehicle_spec *s, int t, td_status st, const td_error *e, td_error *err)
{
    char path[TD_NAME_MAX + 48];
    vehicle_track_path(s, t, "", path, sizeof path);
    return td_error_set(err, st, "%s: %s", path, e->msg);
}

td_status vehicle_build(td_world *world, const td_vehicle_spec *s, td_vehicle_ids *ids, td_error *err)
{
    memset(ids, 0, sizeof *ids);
    if (s->track_count < 1 || s->track_count > TD_VEHICLE_TRACKS_MAX)
        return td_error_set(err, TD_ERR_INPUT, "vehicle '%s': tracks: expected 1 or 2 track systems, got %d",
                            s->name, s->track_count);
    if (!(s->mass > 0.0) || !(s->inertia.m[0][0] > 0.0) || !(s->inertia.m[1][1] > 0.0) ||
        !(s->inertia.m[2][2] > 0.0))
        return td_error_set(err, TD_ERR_INPUT,
                            "vehicle '%s': expected a positive chassis mass and principal inertias, got %g kg",
                            s->name, s->mass);
    /* Two tracks side by side must not overlap: their shoes do not collide with each other (the
       shoe filters leave shoe-shoe pairs out), so the engine would let them pass through. */
    for (int t = 1; t < s->track_count; ++t) {
        const td_track_spec *a = &s->tracks[0], *b = &s->tracks[t];
        double overlap = 0.5 * (a->shoe.width + b->shoe.width) - fabs(a->y - b->y);
        char path[TD_NAME_MAX + 48];
        vehicle_track_path(s, t, "y", path, sizeof path);
        if (overlap > 0.0)
            return td_error_set(err, TD_ERR_INPUT,
                                "%s: track '%s' overlaps track '%s' by %.1f mm across the vehicle (centre "
                                "planes at y = %g and %g m, shoes %g and %g m wide); expected the tracks' "
                                "centre planes at least their mean width apart",
                                path, b->name, a->name, overlap * 1e3, b->y, a->y, b->shoe.width, a->shoe.width);
    }
    /* 1. The frame: by the drop, the lowest grouser tip of any track drop above the floor. */
    td_pose frame = pose(s->position, quat_from_axis_angle(v3(0.0, 0.0, 1.0), s->heading));
    if (s->has_drop) {
        double lowest = INFINITY;
        for (int t = 0; t < s->track_count; ++t) {
            td_track_layout L;
            td_error e = {0};
            td_status st = track_layout(&s->tracks[t], &L, &e);
            if (st != TD_OK) {
                track_layout_free(&L);
                return vehicle_track_error(s, t, st, &e, err);
            }
            lowest = fmin(lowest, track_lowest_point(&s->tracks[t], &L));
            track_layout_free(&L);
        }
        frame.p.z = s->floor_z + s->drop - lowest;
    }
    ids->frame = frame;
    /* 2. The chassis. */
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "%.*s.chassis", (int)(TD_NAME_MAX - 9), s->name);
    b.kind = TD_BODY_DYNAMIC;
    b.mass = s->mass;
    b.inertia = s->inertia;
    b.compute_mass = false;
    b.position = pose_apply(frame, s->com);
    b.orientation = frame.q;
    ids->chassis = world_add_body(world, &b);
    /* 3. The tracks. */
    for (int t = 0; t < s->track_count; ++t) {
        td_error e = {0};
        td_status st = track_build(world, &s->tracks[t], frame, ids->chassis, s->com, &ids->tracks[t], &e);
        if (st != TD_OK) return vehicle_track_error(s, t, st, &e, err);
        ids->track_count = t + 1;
    }
    return TD_OK;
}
