#!/usr/bin/env python3
"""Writes the ripples integrity header (src/ripples/io/sealed_file.hpp) into the 512-byte user
block of HDF5 files, as ripples does when it saves a bed or a checkpoint. For test inputs made by
editing a ripples file with h5py (the header no longer matches) or by h5repack/h5jam (a user
block of zeros): seal.py FILE...   It refuses a file whose user block is missing."""
import hashlib
import struct
import sys

BLOCK = 512
MAGIC = b"RIPPLES-SEALED\n\0"
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def seal(path):
    with open(path, "r+b") as f:
        data = f.read()
        if len(data) <= BLOCK or data[BLOCK:BLOCK + 8] != HDF5_SIGNATURE:
            sys.exit(f"seal.py: {path}: no HDF5 superblock after a {BLOCK}-byte user block")
        header = MAGIC + struct.pack("<QQ", 1, len(data)) + hashlib.sha256(data[BLOCK:]).digest()
        f.seek(0)
        f.write(header + b"\0" * (BLOCK - len(header)))


if __name__ == "__main__":
    for p in sys.argv[1:]:
        seal(p)
