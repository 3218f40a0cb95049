<?xml version='1.0'?>
<!DOCTYPE home [<!ENTITY bed "<pieceOfFurniture name='Double bed' width='163' depth='208' height='88' x='170' y='150'/>">]>
<home version='7000'>
  &bed;&bed;
  <room name='Bedroom'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='300'/><point x='0' y='300'/></room>
</home>
