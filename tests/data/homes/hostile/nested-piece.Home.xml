<?xml version='1.0'?>
<home version='7000'>
  <pieceOfFurniture id='bed' name='Double bed' width='163' depth='208' height='88' x='200' y='150'><pieceOfFurniture id='stool' name='Stool' width='40' depth='40' height='45' x='100' y='100'/></pieceOfFurniture>
  <room name='Bedroom'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='300'/><point x='0' y='300'/></room>
</home>
