#!/usr/bin/env python3
"""Reads a .vtp frame with VTK's own XML PolyData reader and prints what it holds as JSON.

Usage: read_vtp.py FRAME.vtp

The JSON: number_of_points, number_of_verts, the field data and point data arrays (each
with its VTK type and its tuples), the points, and the vertices' offsets and connectivity
as VTK holds them. Floats are printed with repr, so a double reads back bit for bit. Any
error or warning from VTK exits with status 1.
"""

import json
import sys

from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def arrays(data):
    out = {}
    for k in range(data.GetNumberOfArrays()):
        a = data.GetAbstractArray(k)
        out[a.GetName()] = {
            "type": a.GetDataTypeAsString(),
            "components": a.GetNumberOfComponents(),
            "tuples": [list(a.GetTuple(i)) for i in range(a.GetNumberOfTuples())],
        }
    return out


def values(a):
    return [a.GetValue(i) for i in range(a.GetNumberOfValues())]


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: read_vtp.py FRAME.vtp")
    path = sys.argv[1]
    reader = vtkXMLPolyDataReader()
    if not reader.CanReadFile(path):
        sys.exit(f"{path}: not a VTK XML PolyData file")
    complaints = []
    for event in ("ErrorEvent", "WarningEvent"):
        reader.AddObserver(event, lambda _obj, ev: complaints.append(ev))
    reader.SetFileName(path)
    reader.Update()
    if complaints:
        sys.exit(f"{path}: VTK reported {', '.join(complaints)}")
    poly = reader.GetOutput()
    points = poly.GetPoints()
    verts = poly.GetVerts()
    json.dump(
        {
            "number_of_points": poly.GetNumberOfPoints(),
            "number_of_verts": poly.GetNumberOfVerts(),
            "points_type": points.GetData().GetDataTypeAsString(),
            "points": [list(points.GetPoint(i)) for i in range(points.GetNumberOfPoints())],
            "field_data": arrays(poly.GetFieldData()),
            "point_data": arrays(poly.GetPointData()),
            "verts_offsets": values(verts.GetOffsetsArray()),
            "verts_connectivity": values(verts.GetConnectivityArray()),
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main()
