<PlusConfiguration version="2.1">
  <CoordinateDefinitions>
    <Transform From="Image" To="Probe" Matrix="0.1 0 0 1  0 0.1 0 2  0 0 0.1 3  0 0 0 1"/>
    <Transform From="Phantom" To="Reference" Matrix="1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1"/>
  </CoordinateDefinitions>
  <VolumeReconstruction OutputSpacing="0.5 0.5 0.5" OutputOrigin="0 0 0" OutputExtent="0 9 0 9 0 9"
    ClipRectangleOrigin="2 3" ClipRectangleSize="100 80" FanAnglesDeg="-30 30" FanOriginPixel="50 0"
    FanRadiusStartPixel="5" FanRadiusStopPixel="70" Interpolation="NEAREST_NEIGHBOR"
    CompoundingMode="MAXIMUM" FillHoles="ON" NumberOfThreads="2" SkipInterval="2">
    <HoleFilling>
      <HoleFillingElement Type="GAUSSIAN" Size="3" Stdev="0.667" MinimumKnownVoxelsRatio="0.5"/>
      <HoleFillingElement Type="STICK" StickLengthLimit="9" NumberOfSticksToUse="1"/>
    </HoleFilling>
  </VolumeReconstruction>
</PlusConfiguration>
