"""Rule task_reference: pi* by SAC on a continuous task's true reward, with E* and E_hat."""
import sys
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy.experiments import model_free_config  # noqa: E402
from reward_privacy.planners.model_free import save_reference, task_reference  # noqa: E402


def main(sm) -> None:
    task, seed = sm.wildcards.task, int(sm.wildcards.seed)
    cfg = model_free_config(sm.params.cfg["model_free"])
    ref = task_reference(task, seed, cfg)
    save_reference(ref, str(Path(sm.output.meta).parent))  # writes both outputs (each atomically)
    print(f"[task_reference] {task} seed {seed}: E*={ref.e_star.mean:.4g} (se {ref.e_star.se:.2g}) "
          f"E_hat={ref.e_hat.mean:.4g} ({ref.cpu_seconds:.1f} CPU s)", file=sys.stderr)


main(snakemake)  # noqa: F821
