/* src/mb/vehicle.h: a tracked vehicle (SPEC 2.5): a chassis body (mass, inertia, centre of mass) with
 * one or two track systems hung on it. With one track, the world's planar lock (TD_PLANAR_XZ)
 * turns it into the papers' 2-D models.
 */
#ifndef TD_VEHICLE_H
#define TD_VEHICLE_H

#include "track.h"

enum { TD_VEHICLE_TRACKS_MAX = 2 };

typedef struct td_vehicle_spec {
    char name[TD_NAME_MAX];
    double mass;              /* kg       the chassis body alone (shoes and wheels are bodies of their own) */
    td_mat3 inertia;          /* kg*m^2   chassis, about its centre of mass, vehicle axes */
    td_vec3 com;              /* m        chassis centre of mass, vehicle frame */
    td_vec3 position;         /* m        world position of the vehicle frame's origin */
    double heading;           /* rad      about world z (0: driving along +x) */
    bool has_drop;            /* place the vehicle by drop instead of position.z */
    double drop;              /* m        lowest grouser tip this far above floor_z at the start */
    double floor_z;           /* m        the floor the drop is measured from */
    td_track_spec tracks[TD_VEHICLE_TRACKS_MAX];
    int track_count;          /* 1 or 2 */
} td_vehicle_spec;

td_vehicle_spec td_vehicle_spec_default(void);

typedef struct td_vehicle_ids {
    td_body_id chassis;
    td_track_ids tracks[TD_VEHICLE_TRACKS_MAX];
    int track_count;
    td_pose frame;            /* the vehicle frame's world pose as built */
} td_vehicle_ids;

/* Builds the chassis and its tracks. Bad specs (no track, a track that does not close, ...) are
   TD_ERR_INPUT naming the vehicle and the track. */
td_status vehicle_build(struct td_world *world, const td_vehicle_spec *spec, td_vehicle_ids *ids, td_error *err);
void vehicle_ids_free(td_vehicle_ids *ids);

#endif
