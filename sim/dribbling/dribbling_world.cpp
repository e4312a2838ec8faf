// The dribbling physics on Box2D 2.4. As in sim/ballpush: lengths in centimetres inside Box2D
// (its slop and skin are sized for metre-scale bodies), masses in kg; no gravity, ground
// friction on the ball from a b2FrictionJoint (force ball_decel * m); the robot is kinematic
// (its velocity is set before each physics step), so the ball never slows or turns it; the
// world is rebuilt at every placement so nothing carries over between episodes.
#include "dribbling_world.h"

#include <box2d/box2d.h>

#include <cmath>
#include <new>

namespace {
constexpr double kUnits = 100.0;
constexpr double kPi = 3.14159265358979323846;
float u(double m) { return static_cast<float>(m * kUnits); }
} // namespace

struct db_world {
    dribbling_preset_t p;
    b2World *world;
    b2Body *robot;
    b2Body *ball;
};

static b2World *build(const dribbling_preset_t &p, const field_pose_t &rp, const field_point_t &bp,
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
        rd.position.Set(u(rp.x), u(rp.y));
        rd.angle = static_cast<float>(rp.theta);
        rd.allowSleep = false;
        b2Body *robot = world->CreateBody(&rd);
        b2CircleShape rc;
        rc.m_radius = u(p.robot_radius);
        b2FixtureDef rf;
        rf.shape = &rc;
        rf.friction = 0.0f;
        rf.restitution = static_cast<float>(p.ball_restitution);
        rf.restitutionThreshold = u(0.005);
        robot->CreateFixture(&rf);

        b2BodyDef bd;
        bd.type = b2_dynamicBody;
        bd.position.Set(u(bp.x), u(bp.y));
        bd.allowSleep = false;
        b2Body *ball = world->CreateBody(&bd);
        b2CircleShape bc;
        double r = p.ball_radius * kUnits;
        bc.m_radius = static_cast<float>(r);
        b2FixtureDef bf;
        bf.shape = &bc;
        bf.density = static_cast<float>(p.ball_mass / (kPi * r * r));
        bf.friction = 0.0f;
        bf.restitution = static_cast<float>(p.ball_restitution);
        bf.restitutionThreshold = u(0.005);
        ball->CreateFixture(&bf);

        b2FrictionJointDef fj;
        fj.Initialize(ground, ball, ball->GetWorldCenter());
        fj.maxForce = static_cast<float>(p.ball_mass * p.ball_decel * kUnits);
        fj.maxTorque = 0.0f;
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

db_world_t *db_world_create(const dribbling_preset_t *p, const field_pose_t *robot,
                            const field_point_t *ball)
{
    db_world_t *w = new (std::nothrow) db_world_t;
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

void db_world_destroy(db_world_t *w)
{
    if (!w)
        return;
    delete w->world;
    delete w;
}

int db_world_place(db_world_t *w, const field_pose_t *robot, const field_point_t *ball)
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

void db_world_step(db_world_t *w, double vx, double vy, double omega, double dt)
{
    w->robot->SetLinearVelocity(b2Vec2(u(vx), u(vy)));
    w->robot->SetAngularVelocity(static_cast<float>(omega));
    w->world->Step(static_cast<float>(dt), 8, 3);
}

void db_world_get(const db_world_t *w, field_pose_t *robot, field_point_t *ball)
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
