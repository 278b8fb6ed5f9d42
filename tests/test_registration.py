"""``import sapomdp`` registers the Gymnasium ids, before or after gymnasium's own import,
without importing gymnasium itself (each case in a fresh interpreter)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.processes import die_with_parent, sapomdp_env

IDS = ("sapomdp/SharedAutonomy-v0", "sapomdp/SharedAutonomyContinuous-v0")


def _python(code: str) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True, text=True, env=sapomdp_env(), timeout=300,
        preexec_fn=die_with_parent, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.parametrize("env_id", IDS)
def test_import_sapomdp_then_gymnasium_makes_the_environment(env_id: str) -> None:
    out = _python(
        "import sys, sapomdp\n"
        "print('gymnasium' in sys.modules)\n"
        "import gymnasium\n"
        f"env = gymnasium.make({env_id!r})\n"
        "obs, info = env.reset(seed=0)\n"
        "print(sorted(obs))\n"
        "print('sapomdp.envs' in sys.modules)\n"
    )
    assert out.splitlines() == [
        "False",  # import sapomdp did not import gymnasium
        "['ee_position', 'goal_positions', 'operator_input']",
        "True",
    ]


def test_gymnasium_first_then_sapomdp_registers_without_importing_the_environments() -> None:
    out = _python(
        "import sys, gymnasium, sapomdp\n"
        f"print([gymnasium.spec(i).id for i in {IDS!r}])\n"
        "print('sapomdp.envs' in sys.modules, 'mujoco' in sys.modules)\n"
    )
    assert out.splitlines() == [str(list(IDS)), "False False"]


def test_without_gymnasium_import_sapomdp_still_works() -> None:
    """gymnasium missing (a finder refuses it, as an absent package does): ``import sapomdp``
    is fine and importing gymnasium raises the usual ModuleNotFoundError."""
    out = _python(
        "import sys\n"
        "class Absent:\n"
        "    def find_spec(self, name, path, target=None):\n"
        "        if name == 'gymnasium':\n"
        "            raise ModuleNotFoundError(\"No module named 'gymnasium'\", name=name)\n"
        "sys.meta_path.insert(0, Absent())\n"
        "import sapomdp\n"
        "try:\n"
        "    import gymnasium\n"
        "except ModuleNotFoundError as exc:\n"
        "    print(exc.name)\n"
        "print(sapomdp.__version__)\n"
    )
    assert out.splitlines() == ["gymnasium", "0.1.0"]
