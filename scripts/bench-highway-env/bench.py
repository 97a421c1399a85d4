"""highway-env's throughput on a scene the size of ours: the baseline of `make bench`'s simulator.

Prints JSON with vehicle steps per second for two loops, each for about SECONDS of wall time
(resets not timed, as in `triple-gail bench sim`):
  observeEveryStep  one 10 Hz simulation step and a Kinematics observation per env step (our loop)
  observeEvery10    ten 10 Hz simulation steps per observation (highway-env's own default ratio)
and `baseline`, the faster of the two, which the summary divides by.
"""
import json
import sys
import time

import gymnasium as gym
import highway_env  # noqa: F401 (registers the environments)


def run(policy_frequency: int, seconds: float) -> dict:
    env = gym.make("highway-v0", render_mode=None, config={
        "vehicles_count": 44,  # ours has about 45 cars on the road, ego included
        "lanes_count": 5,
        "simulation_frequency": 10,
        "policy_frequency": policy_frequency,
        "duration": 10_000,
        "observation": {"type": "Kinematics"},
    })
    per_step = 10 // policy_frequency
    env.reset(seed=0)
    steps = vehicle_steps = 0
    elapsed = 0.0
    seed = 0
    while elapsed < seconds:
        t0 = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(1)  # IDLE
        elapsed += time.perf_counter() - t0
        steps += per_step
        vehicle_steps += per_step * len(env.unwrapped.road.vehicles)
        if terminated or truncated:
            seed += 1
            env.reset(seed=seed)
    return {"vehicleStepsPerS": vehicle_steps / elapsed, "vehicles": vehicle_steps / steps}


def main() -> None:
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    every = run(10, seconds)
    every10 = run(1, seconds)
    print(json.dumps({
        "highwayEnv": getattr(highway_env, "__version__", None),
        "observeEveryStep": every,
        "observeEvery10": every10,
        "baseline": max(every["vehicleStepsPerS"], every10["vehicleStepsPerS"]),
    }))


if __name__ == "__main__":
    main()
