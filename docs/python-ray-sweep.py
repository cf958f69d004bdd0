"""A sweep of the robot's training over seeds and a setting with Ray: one
Ray task a run, the same table as running them one after another.

    pip install ./python "ray>=2"
    python docs/python-ray-sweep.py                      # a local Ray, one worker a core
    python docs/python-ray-sweep.py --address auto       # on a cluster node (ray start ...)
    python docs/python-ray-sweep.py --sequential         # no Ray: the same table

On a cluster, every node needs the package (`pip install ./python` there,
or a runtime_env); `ray.init(address=...)` connects, and Ray spreads the
tasks over the nodes' cores. docs/python.md, "Sweeps with Ray".
"""

import argparse

from lcs_robot import sweep


def main(argv=None) -> list:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds 1..N")
    parser.add_argument("--steps", type=int, default=100_000, help="training cycles of each run")
    parser.add_argument("--eval-steps", type=int, default=20_000, help="frozen cycles of each evaluation")
    parser.add_argument("--address", help="a Ray cluster's address (default: a local Ray)")
    parser.add_argument("--sequential", action="store_true", help="run in this process, without Ray")
    args = parser.parse_args(argv)

    runs = sweep.grid(range(1, args.seeds + 1), trainer_random=[0.25, 0.5])
    for run in runs:
        run.update(steps=args.steps, eval_steps=args.eval_steps)
    if args.sequential:
        table = sweep.run_sequential(runs)
    else:
        import ray

        ray.init(address=args.address)
        try:
            table = sweep.run_with_ray(runs)
        finally:
            ray.shutdown()
    print(f"{'seed':>4} {'trainer_random':>14} {'exploit':>8} {'catch rate':>10}")
    for row in table:
        print(f"{row['seed']:>4} {row['trainer_random']:>14} {row['exploit_correct_ratio']:>8.4f} "
              f"{row['catch_rate_vs_teacher'] or 0:>10.4f}")
    return table


if __name__ == "__main__":
    main()
