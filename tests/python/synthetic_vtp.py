"""A binary VTK XML PolyData snapshot for the synthetic output folders of the Python tests."""

import numpy as np
import vtk
from vtk.util import numpy_support


def write_vtp(path, xy, arrays, verts=False):
    """Points xy (N x 2, z = 0), the given point arrays (name -> N or N x 3), optional verts."""
    n = len(xy)
    points = vtk.vtkPoints()
    points.SetData(numpy_support.numpy_to_vtk(np.column_stack([xy, np.zeros(n)]), deep=True))
    poly = vtk.vtkPolyData()
    poly.SetPoints(points)
    if verts:
        cells = vtk.vtkCellArray()
        for i in range(n):
            cells.InsertNextCell(1)
            cells.InsertCellPoint(i)
        poly.SetVerts(cells)
    for name, values in arrays.items():
        array = numpy_support.numpy_to_vtk(values, deep=True)
        array.SetName(name)
        poly.GetPointData().AddArray(array)
    writer = vtk.vtkXMLPolyDataWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(poly)
    writer.SetDataModeToBinary()
    if writer.Write() != 1:
        raise RuntimeError(f"could not write {path}")
