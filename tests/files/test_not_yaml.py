"""A path can name any file (``machine: /etc/shadow``, a private key): an error about a file
that is not one of hydrotraj's names the file and what is wrong, and never quotes what it
holds. Ordinary field errors of real machine files still quote their short values."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from hydrotraj.errors import InputError
from hydrotraj.files import build, examples

SECRET = "Hunter2_secret_9f3a1c5e"
"""A secret-looking string (it reads as a field's name too): never in a message."""
HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]

FILES: dict[str, bytes] = {
    # Parses as a mapping of its lines: each line is a key.
    "shadow": "".join(
        f"{user}:$6${SECRET}${i}:19000:0:99999:7:::\n" for i, user in enumerate(["root", "bin"])
    ).encode(),
    "private key": (
        f"-----BEGIN OPENSSH PRIVATE KEY-----\nb3BlbnNzaC1rZXktdjEAAAAA{SECRET}AAAA\n"
        "-----END OPENSSH PRIVATE KEY-----\n"
    ).encode(),
    "environment": f"export TOKEN={SECRET}\n".encode(),
    "a name-like key and its secret": f"{SECRET}: {SECRET}\n".encode(),
    "credentials as JSON": f'{{"auths": {{"registry": {{"auth": "{SECRET}"}}}}}}'.encode(),
    "a line given twice": f"{SECRET}:x: 1\n{SECRET}:x: 1\n".encode(),
    "a tag": f"!{SECRET} value\n".encode(),
    "a tagged number": f"name: x\ndh: !!int {SECRET}\n".encode(),
    "a tagged true/false": f"name: x\ndh: !!bool {SECRET}\n".encode(),  # was a KeyError
    "a tagged date": f"name: x\ndh: !!timestamp {SECRET}\n".encode(),  # was an AttributeError
    "a known field among lines": f"name: x\nroot:{SECRET}:1: 1\n".encode(),
    "binary": b"\x89PNG\r\n\x1a\n\x00" + SECRET.encode() + b"\xff\xfe",
}


@pytest.mark.parametrize("role", ["machine", "task"])
@pytest.mark.parametrize("what", sorted(FILES))
def test_a_file_that_is_not_yaml_is_refused_without_its_content(
    tmp_path: Path, what: str, role: str
) -> None:
    path = tmp_path / "secret"
    path.write_bytes(FILES[what])
    with pytest.raises(InputError) as caught:
        build.load_case(*((path, None) if role == "machine" else (None, path)))
    message = str(caught.value)
    assert caught.value.source == str(path)
    assert SECRET not in message and "$6$" not in message and "BEGIN" not in message, message


def test_shadow_is_said_to_be_no_machine_file(tmp_path: Path) -> None:
    path = tmp_path / "shadow"
    path.write_bytes(FILES["shadow"])
    with pytest.raises(InputError) as caught:
        build.load_case(path, None)
    assert caught.value.problem.startswith(
        "is not a machine file: none of its 2 top-level keys is a field of one"
    )
    assert "actuators" in caught.value.problem  # what a machine file holds


def test_the_study_command_and_check_never_print_the_file(tmp_path: Path) -> None:
    """The issue's reproduction: ``machine: /etc/shadow`` in a study file, and ``check`` on
    the file itself; exit 2, one paragraph, nothing of the file on stdout or stderr."""
    examples.write_example(tmp_path)
    shadow = tmp_path / "shadow"
    shadow.write_bytes(FILES["shadow"])
    (tmp_path / "leak.yaml").write_text(
        f"machine: {shadow}\ntask: task.yaml\naxes:\n  - path: task.duration\n    values: [6 s]\n"
    )
    commands = [
        ["sweep", str(tmp_path / "leak.yaml"), "--out", str(tmp_path / "out")],
        ["check", str(shadow), str(tmp_path / "task.yaml")],
    ]
    for command in commands:
        result = subprocess.run([*HYDROTRAJ, *command], capture_output=True, text=True, timeout=120)
        assert result.returncode == 2, result.stderr
        assert "Traceback" not in result.stderr and result.stderr.startswith("error:")
        assert SECRET not in result.stderr + result.stdout, result.stderr
        assert "is not a machine file" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_real_files_field_errors_still_quote_its_short_values(tmp_path: Path) -> None:
    text = examples.example_text("machine.yaml")
    path = tmp_path / "machine.yaml"
    path.write_text(text.replace("max_flow: 125 L/min", "max_flow: 125 bar"))
    with pytest.raises(InputError) as caught:
        build.load_case(path, None)
    assert caught.value.field == "pumps[0].max_flow"
    assert "found '125 bar'" in caught.value.problem
    path.write_text(text.replace("bore: 100 mm", "bor: 100 mm"))
    with pytest.raises(InputError) as caught:
        build.load_case(path, None)
    assert "unknown field 'bor'" in str(caught.value)
