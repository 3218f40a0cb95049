<?xml version='1.0'?>
<home version='7000' wallHeight='250'>
  <level id='level0' name='Ground floor' elevation='0' floorThickness='12' height='250' elevationIndex='0'/>
  <level id='level1' name='Upstairs' elevation='250' floorThickness='12' height='250' elevationIndex='1'/>
  <pieceOfFurniture level='level0' id='bed' catalogId='eTeks#bed140x190' name='Double bed' width='163' depth='208' height='88' x='200' y='150' angle='0'/>
  <pieceOfFurniture level='level0' id='wardrobe' catalogId='eTeks#wardrobe' name='Wardrobe' width='100' depth='58' height='211' x='330' y='40' angle='3.1415927'/>
  <pieceOfFurniture level='level1' id='desk' catalogId='eTeks#desk' name='Desk' width='120' depth='60' height='74' x='100' y='250' angle='0'/>
  <wall id='w0' level='level0' xStart='0' yStart='0' xEnd='400' yEnd='0' thickness='10'/>
  <wall id='w1' level='level1' xStart='0' yStart='0' xEnd='400' yEnd='0' thickness='10'/>
  <room id='r0' level='level0' name='Bedroom'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='300'/><point x='0' y='300'/></room>
  <room id='r1' level='level1' name='Study'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='300'/><point x='0' y='300'/></room>
</home>
