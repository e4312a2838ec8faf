// The ball-pushing physics on Box2D 2.4: the only C++ of the simulator.
//
// Choices, and why:
// - Box2D works in centimetres here (kUnits = 100 per metre). Its tolerances are fixed in
//   metres for 0.1..10 m objects: linear slop 5 mm, polygon skin 10 mm. At 1 unit = 1 m the
//   75 mm robot would collide as a 95 mm one and rest 5 mm into the 42.7 mm ball. In centimetres
//   the skin is 0.1 mm and the slop 0.05 mm. Masses stay in kg (densities are per unit^2), so
//   forces are kg*cm/s^2 and torques kg*cm^2/s^2.
// - Top-down, no gravity. The ball gets its ground contact from a b2FrictionJoint to a static
//   ground body: rolling resistance mu*m*g against translation, a small torque against spin.
//   Its Box2D mass is ball_inertia_factor * m, the translational inertia of a rolling sphere.
// - The robot is a KINEMATIC box driven by setting its velocity to the wheel kinematics (v along
//   its heading, omega) before every physics step: its wheels grip and its speed-controlled,
//   8:1 geared motors hold the wheel speeds against a 46 g ball, so the ball cannot slow or
//   turn it, and it cannot slide sideways. Box2D then solves the contact with the ball as against
//   an infinite mass (the 0.55 kg robot is 12 times the ball's rolling mass). A dynamic body
//   with its velocity set each step was tried first: the contact solver's position correction
//   turned it by ~0.1 mrad per sub-step while pushing off-centre (1.7 deg in 2 s), an artefact;
//   the wheel model (speed and acceleration limits) stays exact and outside Box2D either way.
// - The world is rebuilt at every episode start so no contact cache or proxy numbering carries
//   over: an episode is a function of its start and its random stream only.
#include "ballpush_world.h"

#include <box2d/box2d.h>

#include <cmath>
#include <new>

namespace {

constexpr double kUnits = 100.0; // Box2D length units per metre
constexpr double kPi = 3.14159265358979323846;

float to_units(double metres) { return static_cast<float>(metres * kUnits); }

} // namespace

struct bp_world {
    ballpush_preset_t p;
    b2World *world;
    b2Body *robot;
    b2Body *ball;
};

// Builds a complete world at the given poses; returns nullptr when out of memory.
static b2World *build(const ballpush_preset_t &p, const field_pose_t &rp, const field_point_t &bp,
                      b2Body **robot_out, b2Body **ball_out)
{
    b2World *world = new (std::nothrow) b2World(b2Vec2(0.0f, 0.0f));
    if (!world)
        return nullptr;
    try {
        // Nothing here moves fast enough to tunnel (at most 1 cm per step against a 4.3 cm ball,
        // ballpush_preset_check), so the time-of-impact pass would only cost time.
        world->SetContinuousPhysics(false);
        b2BodyDef gd;
        b2Body *ground = world->CreateBody(&gd);

        b2BodyDef rd;
        rd.type = b2_kinematicBody;
        rd.position.Set(to_units(rp.x), to_units(rp.y));
        rd.angle = static_cast<float>(rp.theta);
        rd.allowSleep = false;
        b2Body *robot = world->CreateBody(&rd);
        b2PolygonShape box;
        float half = to_units(p.robot_size / 2);
        box.SetAsBox(half, half);
        b2FixtureDef rf;
        rf.shape = &box;
        rf.friction = static_cast<float>(p.robot_friction);
        rf.restitution = static_cast<float>(p.robot_restitution);
        rf.restitutionThreshold = to_units(p.restitution_threshold);
        robot->CreateFixture(&rf);

        b2BodyDef bd;
        bd.type = b2_dynamicBody;
        bd.position.Set(to_units(bp.x), to_units(bp.y));
        bd.allowSleep = false;
        b2Body *ball = world->CreateBody(&bd);
        b2CircleShape circle;
        double r_units = p.ball_diameter / 2 * kUnits;
        circle.m_radius = static_cast<float>(r_units);
        b2FixtureDef bf;
        bf.shape = &circle;
        bf.density =
            static_cast<float>(p.ball_mass * p.ball_inertia_factor / (kPi * r_units * r_units));
        bf.friction = static_cast<float>(p.ball_friction);
        bf.restitution = static_cast<float>(p.ball_restitution);
        bf.restitutionThreshold = to_units(p.restitution_threshold);
        ball->CreateFixture(&bf);

        b2FrictionJointDef fj;
        fj.Initialize(ground, ball, ball->GetWorldCenter());
        fj.collideConnected = false;
        double weight = p.ball_mass * p.gravity; // N
        fj.maxForce = static_cast<float>(p.ball_rolling_mu * weight * kUnits);
        fj.maxTorque = static_cast<float>(p.ball_spin_mu * weight * r_units * kUnits);
        world->CreateJoint(&fj);

        *robot_out = robot;
        *ball_out = ball;
        return world;
    } catch (const std::bad_alloc &) {
        delete world;
        return nullptr;
    }
}

extern "C" {

bp_world_t *bp_world_create(const ballpush_preset_t *p, const field_pose_t *robot,
                            const field_point_t *ball)
{
    bp_world_t *w = new (std::nothrow) bp_world_t;
    if (!w)
        return nullptr;
    w->p = *p;
    w->world = build(w->p, *robot, *ball, &w->robot, &w->ball);
    if (!w->world) {
        delete w;
        return nullptr;
    }
    return w;
}

void bp_world_destroy(bp_world_t *w)
{
    if (!w)
        return;
    delete w->world;
    delete w;
}

int bp_world_place(bp_world_t *w, const field_pose_t *robot, const field_point_t *ball)
{
    b2Body *r = nullptr, *b = nullptr;
    b2World *fresh = build(w->p, *robot, *ball, &r, &b);
    if (!fresh)
        return -1;
    delete w->world;
    w->world = fresh;
    w->robot = r;
    w->ball = b;
    return 0;
}

void bp_world_step(bp_world_t *w, double v, double omega, double dt)
{
    float theta = w->robot->GetAngle();
    float vu = static_cast<float>(v * kUnits);
    w->robot->SetLinearVelocity(b2Vec2(vu * std::cos(theta), vu * std::sin(theta)));
    w->robot->SetAngularVelocity(static_cast<float>(omega));
    w->world->Step(static_cast<float>(dt), w->p.velocity_iterations, w->p.position_iterations);
}

void bp_world_get(const bp_world_t *w, field_pose_t *robot, field_point_t *ball)
{
    if (robot) {
        const b2Vec2 &pos = w->robot->GetPosition();
        robot->x = pos.x / kUnits;
        robot->y = pos.y / kUnits;
        robot->theta = std::remainder(static_cast<double>(w->robot->GetAngle()), 2 * kPi);
    }
    if (ball) {
        const b2Vec2 &pos = w->ball->GetPosition();
        ball->x = pos.x / kUnits;
        ball->y = pos.y / kUnits;
    }
}

} // extern "C"
