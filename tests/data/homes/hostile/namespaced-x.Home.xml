<?xml version='1.0'?>
<home version='7000' xmlns:n='urn:example'>
  <pieceOfFurniture id='desk' catalogId='eTeks#desk' name='Desk' width='120' depth='60' height='74' x='200' n:x='999' y='150'/>
  <room name='Study'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='300'/><point x='0' y='300'/></room>
</home>
