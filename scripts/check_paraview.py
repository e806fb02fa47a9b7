# Opens a ripples run.xdmf in ParaView's own reader and checks what a user would see:
# the number of time steps, the number of grains, the point arrays. Opt-in (ParaView is large):
#   apt-get install paraview python3-paraview
#   pvpython --force-offscreen-rendering scripts/check_paraview.py out/run.xdmf
import sys

from paraview import servermanager
from paraview.simple import OpenDataFile, UpdatePipeline

path = sys.argv[1]
reader = OpenDataFile(path)
if reader is None:
    sys.exit(f"ParaView cannot open {path}")
times = list(reader.TimestepValues) if reader.TimestepValues else []
UpdatePipeline(time=times[-1] if times else None, proxy=reader)
data = servermanager.Fetch(reader)
block = data.GetBlock(0) if data.IsA("vtkMultiBlockDataSet") else data
arrays = [block.GetPointData().GetArrayName(i) for i in range(block.GetPointData().GetNumberOfArrays())]
print(f"reader: {reader.GetXMLName()}, time steps: {len(times)} {times[:3]}..., "
      f"points: {block.GetNumberOfPoints()}, point arrays: {arrays}")
missing = {"diameter", "velocity", "spin", "id"} - set(arrays)
if missing or block.GetNumberOfPoints() == 0 or len(times) < 2:
    sys.exit(f"unexpected content: missing arrays {missing}")
