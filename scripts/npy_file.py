"""The .npy files of the paper's data format, read with the standard library alone.

read(path) gives the header (descr, fortran_order, shape) and the array's bytes in C order;
every helper in scripts/ that reads the recordings uses it. A file that is not an .npy array of
format version 1, 2 or 3 stops the script with an error naming it.
"""
import ast
import struct


def read(path):
    """(header dict, data bytes) of the .npy file at `path`."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:6] != b"\x93NUMPY" or len(data) < 10:
        raise SystemExit(f"{path}: not a .npy file")
    major = data[6]
    if major == 1:
        n_header, start = struct.unpack("<H", data[8:10])[0], 10
    elif major in (2, 3) and len(data) >= 12:
        n_header, start = struct.unpack("<I", data[8:12])[0], 12
    else:
        raise SystemExit(f"{path}: .npy format version {major} is not read here")
    try:
        header = ast.literal_eval(data[start:start + n_header].decode("latin1"))
        shape = tuple(header["shape"])
        header["descr"], header["fortran_order"]
    except (ValueError, SyntaxError, KeyError, TypeError) as e:
        raise SystemExit(f"{path}: unreadable .npy header ({e})")
    if header["fortran_order"]:
        raise SystemExit(f"{path}: a Fortran-order array (C order expected)")
    header["shape"] = shape
    return header, data[start + n_header:]
