-- simcov schema, version 1: studies, missions and their timelines.
-- Applied inside one transaction by the migration runner (pg_store.cc);
-- every child table cascades from missions so a mission is deleted whole.

CREATE TABLE studies (
  id         bigserial PRIMARY KEY,
  name       text NOT NULL UNIQUE CHECK (name <> ''),
  created_at timestamptz NOT NULL DEFAULT now()
);

CREATE TABLE missions (
  id                    bigserial PRIMARY KEY,
  uid                   uuid NOT NULL UNIQUE,
  study_id              bigint REFERENCES studies (id),
  run_index             integer CHECK (run_index >= 0),
  scenario              text NOT NULL CHECK (scenario <> ''),
  scenario_hash         text NOT NULL,
  software_version      text NOT NULL,
  config                json NOT NULL,
  variant               text NOT NULL CHECK (variant IN ('AD', 'OB', 'SB', 'FP')),
  k                     integer NOT NULL CHECK (k >= 1),
  drones                integer NOT NULL CHECK (drones >= 1),
  seed                  numeric(20, 0) NOT NULL
                          CHECK (seed >= 0 AND seed <= 18446744073709551615),
  status                text NOT NULL
                          CHECK (status IN ('completed', 'time_limit', 'failed',
                                            'interrupted')),
  started_at            timestamptz NOT NULL,
  ended_at              timestamptz NOT NULL,
  completed             boolean NOT NULL,
  mission_time_s        double precision NOT NULL,  -- simulated seconds
  coverage_fraction     double precision NOT NULL,  -- 0..1, world truth
  mean_delta_px_per_m   double precision,           -- null: nothing captured
  messages_sent         bigint NOT NULL CHECK (messages_sent >= 0),
  messages_delivered    bigint NOT NULL CHECK (messages_delivered >= 0),
  messages_dropped      bigint NOT NULL CHECK (messages_dropped >= 0),
  collisions            bigint NOT NULL CHECK (collisions >= 0),
  separation_violations bigint NOT NULL CHECK (separation_violations >= 0),
  wall_time_s           double precision NOT NULL,  -- wall-clock seconds
  sim_speed_factor      double precision NOT NULL,  -- simulated s per wall s
  stored_at             timestamptz NOT NULL DEFAULT now(),
  CHECK (ended_at >= started_at)
);

-- `missions list` filters (newest first) and study look-ups / sweep resume.
CREATE INDEX missions_cell_idx ON missions (scenario, variant, k, drones, id);
CREATE INDEX missions_variant_idx ON missions (variant, k, drones, id);
CREATE INDEX missions_drones_idx ON missions (drones, id);
CREATE INDEX missions_started_at_idx ON missions (started_at, id);
CREATE INDEX missions_study_idx
  ON missions (study_id, scenario, variant, k, drones, run_index);

-- Per-object milestones, simulated seconds; `ord` keeps the record's order.
CREATE TABLE mission_objects (
  mission_id    bigint NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  ord           integer NOT NULL,
  object_id     text NOT NULL CHECK (object_id <> ''),
  detected_at_s double precision,
  ready_at_s    double precision,
  covered_at_s  double precision,
  PRIMARY KEY (mission_id, object_id),
  UNIQUE (mission_id, ord)
);

-- Time per role and distance flown, per drone.
CREATE TABLE mission_drones (
  mission_id bigint NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  ord        integer NOT NULL,
  drone_id   integer NOT NULL CHECK (drone_id >= 1),
  explore_s  double precision NOT NULL,
  observe_s  double precision NOT NULL,
  auction_s  double precision NOT NULL,
  cover_s    double precision NOT NULL,
  distance_m double precision NOT NULL,
  PRIMARY KEY (mission_id, drone_id),
  UNIQUE (mission_id, ord)
);

-- Broker counters per message type.
CREATE TABLE mission_messages (
  mission_id   bigint NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  message_type text NOT NULL CHECK (message_type <> ''),
  sent         bigint NOT NULL CHECK (sent >= 0),
  delivered    bigint NOT NULL CHECK (delivered >= 0),
  dropped      bigint NOT NULL CHECK (dropped >= 0),
  PRIMARY KEY (mission_id, message_type)
);

-- Role timeline: drone `drone_id` held `role` during [start_s, end_s).
CREATE TABLE role_intervals (
  mission_id bigint NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  ord        integer NOT NULL,
  drone_id   integer NOT NULL CHECK (drone_id >= 1),
  role       text NOT NULL
               CHECK (role IN ('explore', 'observe', 'auction', 'cover')),
  start_s    double precision NOT NULL,
  end_s      double precision NOT NULL,
  PRIMARY KEY (mission_id, ord),
  CHECK (end_s >= start_s)
);
CREATE INDEX role_intervals_drone_idx ON role_intervals (mission_id, drone_id);

-- Simultaneous captures: team, partition corners (4 x [x, y, z] metres,
-- flattened), tick and the world's verdict.
CREATE TABLE captures (
  mission_id          bigint NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  ord                 integer NOT NULL,
  group_id            bigint NOT NULL,
  drone_ids           integer[] NOT NULL CHECK (cardinality(drone_ids) >= 1),
  object_id           text NOT NULL CHECK (object_id <> ''),
  partition_corners_m double precision[] NOT NULL
                        CHECK (cardinality(partition_corners_m) = 12),
  tick                bigint NOT NULL CHECK (tick >= 0),
  valid               boolean NOT NULL,
  reason              text NOT NULL,
  PRIMARY KEY (mission_id, ord)
);

-- Sampled trajectories (written with COPY); one sample per drone and time.
CREATE TABLE trajectories (
  mission_id bigint NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  ord        integer NOT NULL,
  drone_id   integer NOT NULL CHECK (drone_id >= 1),
  t_s        double precision NOT NULL,  -- simulated seconds
  x_m        double precision NOT NULL,
  y_m        double precision NOT NULL,
  z_m        double precision NOT NULL,
  yaw_rad    double precision NOT NULL,
  PRIMARY KEY (mission_id, drone_id, t_s)
);
