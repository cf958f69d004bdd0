"""lcs-robot from Python, as a notebook would use it: train the robot,
plot its learning curve, look at its rules and trace, evaluate it on
unseen worlds, and fit XCS to the 20-multiplexer. Copy it cell by cell
(each block below is one), or run it:

    pip install ./python matplotlib
    python docs/python-example.py --figure curve.png

docs/python.md says what each call returns.
"""

import argparse

import matplotlib.pyplot as plt
import numpy as np

import lcs_robot
from lcs_robot._bits import unpack_rows


def learning_curve(result: lcs_robot.TrainResult, path: str) -> None:
    """The cumulative and window ratios per phase, and the frozen
    controller's exploit ratio after each phase, as ``train``'s curve.svg."""
    curve = result.curve
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for phase in dict.fromkeys(curve["phase"]):
        rows = curve[curve["phase"] == phase]
        ax.plot(rows["step"], rows["window"], label=f"{phase}: window ratio")
    ax.plot(curve["step"], curve["cumulative"], color="black", linewidth=2, label="cumulative ratio")
    ends = np.cumsum([phase["steps"] for phase in result["phases"]])
    exploits = [phase["exploit_ratio"] for phase in result["phases"]]
    ax.scatter(ends, exploits, color="black", marker="o", zorder=3, label="exploit ratio after each phase")
    ax.axhline(result["exploit_correct_ratio"], linestyle="--", color="grey", label="frozen exploit ratio")
    ax.set_xlabel("training cycle")
    ax.set_ylabel("correct-move ratio")
    ax.set_ylim(0, 1.05)
    ax.set_title(f"{result['mode']} training, {result['numeric']}, seed {result['seed']}")
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300_000, help="training cycles (train's --steps)")
    parser.add_argument("--figure", default="curve.png", help="where the learning curve goes")
    args = parser.parse_args(argv)

    # Train the robot: the same figures as `host-sim train --json` for the same seed.
    result = lcs_robot.train(steps=args.steps, seed=1, numeric="i16f16", trace=True)
    print(f"frozen correct-move ratio {result['exploit_correct_ratio']:.4f}, "
          f"catches vs the teacher {result['catch_rate_vs_teacher']:.4f}")

    # The learning curve.
    learning_curve(result, args.figure)
    print(f"wrote {args.figure}")

    # The rules, decoded: the strongest rule of each classifier system, the
    # most numerous macro-classifier of each XCS node.
    rules = result.rules.to_list()
    for system in dict.fromkeys(r["system"] for r in rules):
        first = next(r for r in rules if r["system"] == system)
        if first.get("learner") == "xcs":
            print(f"{system:>7}: {first['condition']} : action {first['action']}  "
                  f"(XCS: prediction {first['prediction']:.0f}, numerosity {first['numerosity']})")
        else:
            print(f"{system:>7}: {first['rule']}  {first['meaning']}")

    # The trace: one row a cycle, bits as strings (a DataFrame with pandas).
    trace = result.trace
    print(f"trace: {len(trace)} cycles; the first percept {trace['percept'][0]}")

    # The rules frozen on five generated maps it never saw.
    unseen = lcs_robot.evaluate(result.rules, generated=5, seed=7, steps=5000)
    print(f"unseen worlds: ratio {unseen['exploit_correct_ratio']:.4f}, per map {np.round(unseen['map_ratios'], 3)}")

    # XCS on the 20-multiplexer, scikit-learn style, scored on held-out inputs.
    inputs, labels = lcs_robot.Multiplexer(bits=20, random_state=3).sample(25_000)
    X, y = unpack_rows(inputs, 20), np.array(labels)
    xcs = lcs_robot.XCSClassifier(population=2000, trials=100_000, random_state=1).fit(X[:20_000], y[:20_000])
    score = xcs.score(X[20_000:], y[20_000:])
    print(f"XCS on the 20-multiplexer: held-out accuracy {score:.4f}")
    return {"result": result, "score": score}


if __name__ == "__main__":
    main()
