"""Reading a SQLite write-ahead log (https://sqlite.org/fileformat2.html#walformat), to see
and to make torn tails: frames written after the last commit frame, which SQLite ignores."""

from __future__ import annotations

import struct
import sys
from dataclasses import dataclass
from pathlib import Path

HEADER = 32
FRAME_HEADER = 24
MAGIC_LE, MAGIC_BE = 0x377F0682, 0x377F0683
# WalCkptInfo.nBackfill: after the two copies of the 48-byte WalIndexHdr in the -shm file.
SHM_BACKFILL_OFFSET = 96


@dataclass(frozen=True)
class Wal:
    page_size: int
    frames: int  # valid frames: right salts, checksum chain intact
    commits: list[int]  # 1-based frame numbers of the valid commit frames
    file_size: int

    @property
    def torn_frames(self) -> int:
        """Valid frames after the last commit: a transaction cut short."""
        return self.frames - (self.commits[-1] if self.commits else 0)

    def frame_offset(self, frame: int) -> int:
        """Byte offset of the 1-based `frame` in the file."""
        return HEADER + (frame - 1) * (FRAME_HEADER + self.page_size)


def _checksum(data: bytes, s0: int, s1: int, big_endian: bool) -> tuple[int, int]:
    words = struct.unpack(f"{'>' if big_endian else '<'}{len(data) // 4}I", data)
    for i in range(0, len(words), 2):
        s0 = (s0 + words[i] + s1) & 0xFFFFFFFF
        s1 = (s1 + words[i + 1] + s0) & 0xFFFFFFFF
    return s0, s1


def read_wal(path: Path) -> Wal | None:
    """The WAL at `path` as SQLite would read it on recovery; None if there is none."""
    if not path.exists() or path.stat().st_size < HEADER:
        return None
    raw = path.read_bytes()
    magic, _version, page_size, _ckpt, salt1, salt2, c0, c1 = struct.unpack(">8I", raw[:HEADER])
    if magic not in (MAGIC_LE, MAGIC_BE):
        return None
    big = magic == MAGIC_BE
    s0, s1 = _checksum(raw[:24], 0, 0, big)
    if (s0, s1) != (c0, c1):
        return None  # an invalid header: SQLite ignores the whole file
    frames, commits = 0, []
    size = FRAME_HEADER + page_size
    offset = HEADER
    while offset + size <= len(raw):
        header = raw[offset : offset + FRAME_HEADER]
        _page, db_size, fs1, fs2, f0, f1 = struct.unpack(">6I", header)
        if (fs1, fs2) != (salt1, salt2):
            break  # a frame of an earlier generation of the WAL
        s0, s1 = _checksum(header[:8], s0, s1, big)
        s0, s1 = _checksum(raw[offset + FRAME_HEADER : offset + size], s0, s1, big)
        if (s0, s1) != (f0, f1):
            break
        frames += 1
        if db_size:
            commits.append(frames)
        offset += size
    return Wal(page_size, frames, commits, len(raw))


def backfilled(shm: Path) -> int:
    """Frames a checkpoint already copied into the database file (0 without a -shm)."""
    if not shm.exists() or shm.stat().st_size < SHM_BACKFILL_OFFSET + 4:
        return 0
    with open(shm, "rb") as f:
        f.seek(SHM_BACKFILL_OFFSET)
        return int.from_bytes(f.read(4), sys.byteorder)  # the -shm is in native order
