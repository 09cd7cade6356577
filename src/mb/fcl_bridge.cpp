// src/mb/fcl_bridge.cpp: the only C++ file of trackdem, FCL 0.7 behind the C header fcl_bridge.h.
//
// Why each choice (SPEC 2.2, FCL 0.7 / libccd 2.1 pitfalls):
//  - libccd must be the double build, or GJK/EPA run in float and contact depths at the millimetre
//    scale are noise: checked at compile time from <ccd/config.h>.
//  - collide() reports contact data only with enable_contact and at most num_max_contacts points
//    (defaults: off and 1), so both are set on every request.
//  - meshes are BVHModel<OBBRSS>: FCL copies and rebuilds AABB/KDOP trees on every mesh query.
//  - requests and results live on the stack of each call, so concurrent queries on different
//    objects share nothing of ours (collide.c's broadphase is its own sweep and prune).
//  - no exception crosses into C: every entry point catches and reports "nothing".
#include "fcl_bridge.h"

#include <ccd/config.h>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/halfspace.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <memory>
#include <stdexcept>
#include <vector>

#ifndef CCD_DOUBLE
#error "libccd is not the double-precision build (CCD_DOUBLE unset in <ccd/config.h>); FCL's GJK/EPA would run in float"
#endif

struct td_fcl_object {
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    fcl::CollisionObjectd object;
    explicit td_fcl_object(const std::shared_ptr<fcl::CollisionGeometryd> &g) : geometry(g), object(g) {}
};

namespace {

fcl::Vector3d to_fcl(td_vec3 v) { return fcl::Vector3d(v.x, v.y, v.z); }
td_vec3 from_fcl(const fcl::Vector3d &v) { return v3(v[0], v[1], v[2]); }

td_fcl_object *wrap(const std::shared_ptr<fcl::CollisionGeometryd> &g)
{
    g->computeLocalAABB();
    td_fcl_object *o = new td_fcl_object(g);
    o->object.computeAABB();
    return o;
}

template <class F> td_fcl_object *make(F f) noexcept
{
    try {
        return wrap(f());
    } catch (...) {
        return nullptr;
    }
}

}  // namespace

extern "C" {

td_fcl_object *fcl_bridge_sphere(double radius)
{
    return make([&] { return std::make_shared<fcl::Sphered>(radius); });
}

td_fcl_object *fcl_bridge_box(td_vec3 half)
{
    return make([&] { return std::make_shared<fcl::Boxd>(2.0 * half.x, 2.0 * half.y, 2.0 * half.z); });
}

td_fcl_object *fcl_bridge_cylinder(double radius, double half_length)
{
    return make([&] { return std::make_shared<fcl::Cylinderd>(radius, 2.0 * half_length); });
}

td_fcl_object *fcl_bridge_capsule(double radius, double half_length)
{
    return make([&] { return std::make_shared<fcl::Capsuled>(radius, 2.0 * half_length); });
}

td_fcl_object *fcl_bridge_halfspace(td_vec3 normal, double offset)
{
    return make([&] { return std::make_shared<fcl::Halfspaced>(to_fcl(normal), offset); });
}

td_fcl_object *fcl_bridge_convex(const td_vec3 *vertices, int vertex_count, const int32_t *triangles,
                                 int triangle_count)
{
    return make([&] {
        auto v = std::make_shared<std::vector<fcl::Vector3d>>();
        for (int i = 0; i < vertex_count; ++i) v->push_back(to_fcl(vertices[i]));
        // FCL's face encoding: for each face its corner count, then the corner indices
        auto f = std::make_shared<std::vector<int>>();
        for (int t = 0; t < triangle_count; ++t) {
            f->push_back(3);
            for (int k = 0; k < 3; ++k) f->push_back(triangles[3 * t + k]);
        }
        return std::make_shared<fcl::Convexd>(v, triangle_count, f);
    });
}

td_fcl_object *fcl_bridge_mesh(const td_vec3 *vertices, int vertex_count, const int32_t *triangles,
                               int triangle_count)
{
    return make([&] {
        std::vector<fcl::Vector3d> v;
        std::vector<fcl::Triangle> t;
        v.reserve((size_t)vertex_count);
        t.reserve((size_t)triangle_count);
        for (int i = 0; i < vertex_count; ++i) v.push_back(to_fcl(vertices[i]));
        for (int i = 0; i < triangle_count; ++i)
            t.emplace_back((size_t)triangles[3 * i], (size_t)triangles[3 * i + 1], (size_t)triangles[3 * i + 2]);
        auto m = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        if (m->beginModel(triangle_count, vertex_count) != fcl::BVH_OK || m->addSubModel(v, t) != fcl::BVH_OK ||
            m->endModel() != fcl::BVH_OK)
            throw std::runtime_error("BVH build failed");
        return std::shared_ptr<fcl::CollisionGeometryd>(m);
    });
}

void fcl_bridge_destroy(td_fcl_object *object) { delete object; }

void fcl_bridge_set_pose(td_fcl_object *object, td_pose world)
{
    fcl::Quaterniond q(world.q.w, world.q.x, world.q.y, world.q.z);
    object->object.setTransform(q, to_fcl(world.p));
    object->object.computeAABB();
}

void fcl_bridge_aabb(const td_fcl_object *object, td_vec3 *lo, td_vec3 *hi)
{
    const fcl::AABBd &box = object->object.getAABB();
    *lo = from_fcl(box.min_);
    *hi = from_fcl(box.max_);
}

int fcl_bridge_collide(const td_fcl_object *a, const td_fcl_object *b, int max_contacts, td_fcl_contact *out)
{
    if (max_contacts <= 0) return 0;
    try {
        fcl::CollisionRequestd request((size_t)max_contacts, true);
        fcl::CollisionResultd result;
        fcl::collide(&a->object, &b->object, request, result);
        int n = (int)result.numContacts();
        if (n > max_contacts) n = max_contacts;
        for (int i = 0; i < n; ++i) {
            const fcl::Contactd &c = result.getContact((size_t)i);
            out[i].point = from_fcl(c.pos);
            out[i].normal = from_fcl(c.normal);
            out[i].depth = c.penetration_depth;
        }
        return n;
    } catch (...) {
        return 0;
    }
}

int fcl_bridge_intersect(const td_fcl_object *a, const td_fcl_object *b)
{
    try {
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        fcl::collide(&a->object, &b->object, request, result);
        return result.isCollision() ? 1 : 0;
    } catch (...) {
        return 0;
    }
}

double fcl_bridge_distance(const td_fcl_object *a, const td_fcl_object *b, td_vec3 *point_a, td_vec3 *point_b)
{
    try {
        fcl::DistanceRequestd request(point_a != nullptr || point_b != nullptr);
        fcl::DistanceResultd result;
        fcl::distance(&a->object, &b->object, request, result);
        if (point_a) *point_a = from_fcl(result.nearest_points[0]);
        if (point_b) *point_b = from_fcl(result.nearest_points[1]);
        return result.min_distance;
    } catch (...) {
        return -1.0;
    }
}

}  // extern "C"
