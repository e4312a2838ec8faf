// sim/world2d.h in Box2D 2.4. Choices behind the interface's description:
// - Centimetres (kUnits = 100 per metre): Box2D's tolerances are fixed for 0.1..10 m objects
//   (linear slop 5 mm, polygon skin 10 mm); in centimetres the skin is 0.1 mm and the slop
//   0.05 mm. Masses stay in kg (densities are per unit^2), so forces are kg*cm/s^2 and torques
//   kg*cm^2/s^2.
// - A kinematic robot: the MiaBot's wheels grip and its speed-controlled, geared motors hold
//   the wheel speeds against a 46 g ball. A dynamic body with its velocity set each step was
//   tried first for ball-pushing: the contact solver's position correction turned it by
//   ~0.1 mrad per sub-step while pushing off-centre (1.7 deg in 2 s), an artefact. Wheel models
//   (speed and acceleration limits) stay outside Box2D.
// - No continuous collision: nothing moves fast enough to tunnel (the simulators' preset checks
//   bound a step to 1 cm against a 4.3 cm ball), so the time-of-impact pass would only cost time.
#include "sim/world2d.h"

#include <box2d/box2d.h>

#include <cmath>
#include <new>

namespace {

constexpr double kUnits = 100.0; // Box2D length units per metre
constexpr double kPi = 3.14159265358979323846;

float to_units(double metres) { return static_cast<float>(metres * kUnits); }

} // namespace

struct w2d {
    w2d_def_t def;
    b2World *world;
    b2Body *robot;
    b2Body *ball;
};

// Builds a complete world at the given poses; returns nullptr when out of memory.
static b2World *build(const w2d_def_t &d, const field_pose_t &rp, const field_point_t &bp,
                      b2Body **robot_out, b2Body **ball_out)
{
    b2World *world = new (std::nothrow) b2World(b2Vec2(0.0f, 0.0f));
    if (!world)
        return nullptr;
    try {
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
        b2CircleShape disc;
        b2FixtureDef rf;
        if (d.robot_disc) {
            disc.m_radius = to_units(d.robot_size);
            rf.shape = &disc;
        } else {
            float half = to_units(d.robot_size / 2);
            box.SetAsBox(half, half);
            rf.shape = &box;
        }
        rf.friction = static_cast<float>(d.robot_friction);
        rf.restitution = static_cast<float>(d.robot_restitution);
        rf.restitutionThreshold = to_units(d.restitution_threshold);
        robot->CreateFixture(&rf);

        b2BodyDef bd;
        bd.type = b2_dynamicBody;
        bd.position.Set(to_units(bp.x), to_units(bp.y));
        bd.allowSleep = false;
        b2Body *ball = world->CreateBody(&bd);
        b2CircleShape circle;
        double r_units = d.ball_radius * kUnits;
        circle.m_radius = static_cast<float>(r_units);
        b2FixtureDef bf;
        bf.shape = &circle;
        bf.density = static_cast<float>(d.ball_mass / (kPi * r_units * r_units));
        bf.friction = static_cast<float>(d.ball_friction);
        bf.restitution = static_cast<float>(d.ball_restitution);
        bf.restitutionThreshold = to_units(d.restitution_threshold);
        ball->CreateFixture(&bf);

        b2FrictionJointDef fj;
        fj.Initialize(ground, ball, ball->GetWorldCenter());
        fj.collideConnected = false;
        fj.maxForce = static_cast<float>(d.ground_force * kUnits);
        fj.maxTorque = static_cast<float>(d.spin_force * r_units * kUnits);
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

w2d_t *w2d_create(const w2d_def_t *def, const field_pose_t *robot, const field_point_t *ball)
{
    w2d_t *w = new (std::nothrow) w2d_t;
    if (!w)
        return nullptr;
    w->def = *def;
    w->world = build(w->def, *robot, *ball, &w->robot, &w->ball);
    if (!w->world) {
        delete w;
        return nullptr;
    }
    return w;
}

void w2d_destroy(w2d_t *w)
{
    if (!w)
        return;
    delete w->world;
    delete w;
}

int w2d_place(w2d_t *w, const field_pose_t *robot, const field_point_t *ball)
{
    b2Body *r = nullptr, *b = nullptr;
    b2World *fresh = build(w->def, *robot, *ball, &r, &b);
    if (!fresh)
        return -1;
    delete w->world;
    w->world = fresh;
    w->robot = r;
    w->ball = b;
    return 0;
}

static void step(w2d_t *w, b2Vec2 velocity, double omega, double dt)
{
    w->robot->SetLinearVelocity(velocity);
    w->robot->SetAngularVelocity(static_cast<float>(omega));
    w->world->Step(static_cast<float>(dt), w->def.velocity_iterations, w->def.position_iterations);
}

void w2d_step_heading(w2d_t *w, double v, double omega, double dt)
{
    float theta = w->robot->GetAngle();
    float vu = static_cast<float>(v * kUnits);
    step(w, b2Vec2(vu * std::cos(theta), vu * std::sin(theta)), omega, dt);
}

void w2d_step_xy(w2d_t *w, double vx, double vy, double omega, double dt)
{
    step(w, b2Vec2(to_units(vx), to_units(vy)), omega, dt);
}

void w2d_get(const w2d_t *w, field_pose_t *robot, field_point_t *ball)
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
