# Run by pvbatch: opens a native file with ParaView's VTKHDF reader and prints
# the cell count and the volumes ParaView computes (Cell Size filter).
import sys

from paraview.simple import CellSize, VTKHDFReader, servermanager

reader = VTKHDFReader(FileName=sys.argv[1])
sizes = CellSize(Input=reader)
sizes.ComputeVolume = 1
sizes.UpdatePipeline()
out = servermanager.Fetch(sizes)
vol = out.GetCellData().GetArray("Volume")
values = [vol.GetValue(i) for i in range(vol.GetNumberOfTuples())]
names = [out.GetCellData().GetArrayName(i) for i in range(out.GetCellData().GetNumberOfArrays())]
print("cells %d points %d" % (out.GetNumberOfCells(), out.GetNumberOfPoints()))
print("arrays %s" % ",".join(sorted(names)))
print("volume sum %.15g min %.6g" % (sum(values), min(values)))
