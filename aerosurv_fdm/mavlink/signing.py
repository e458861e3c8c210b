"""Signing keys: made by `aerosurv keygen`, read by `--signing-key`, never stored in a mission.

Why a passphrase file: MAVProxy derives its key as sha256(passphrase) (`signing key PASS`),
so the same file configures our vehicles, our pilot and a MAVProxy operator, with no key
material ever crossing the link (SETUP_SIGNING would send it in plaintext).
"""

from __future__ import annotations

import hashlib
import os
import secrets
import stat
from pathlib import Path

from aerosurv_fdm.errors import AerosurvError


def key_from_passphrase(passphrase: str) -> bytes:
    """The 32-byte MAVLink2 secret key, as MAVProxy derives it."""
    return hashlib.sha256(passphrase.encode()).digest()


def generate(path: Path, force: bool = False) -> str:
    """Write a fresh random passphrase to `path` (mode 0600); returns it."""
    if path.exists() and not force:
        raise AerosurvError(f"{path}: exists; pass --force to replace it (old peers will be locked out)")
    passphrase = secrets.token_hex(24)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(passphrase + "\n")
    os.chmod(path, 0o600)
    return passphrase


def load_key(path: Path) -> bytes:
    """The key in a passphrase file; refuses empty and group/world-readable files."""
    try:
        mode = path.stat().st_mode
        text = path.read_text(encoding="utf-8").strip()
    except OSError as exc:
        raise AerosurvError(f"--signing-key {path}: cannot read: {exc.strerror}") from None
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise AerosurvError(f"--signing-key {path}: readable by others; run chmod 600 {path}")
    if len(text) < 16:
        raise AerosurvError(f"--signing-key {path}: passphrase too short (make one with aerosurv keygen)")
    return key_from_passphrase(text)
