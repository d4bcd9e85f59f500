<?xml version="1.0" encoding="utf-8"?>
<!-- A grey homogeneous cube (sigma_t 2, albedo 0.9, isotropic phase) behind a null boundary,
     resting just above a diffuse floor, lit by a 1x1 area light above and a dim constant
     environment. Loads unchanged in turbida and Mitsuba 3 (volpath). -->
<scene version="3.0.0">
    <default name="res" value="256"/>
    <default name="spp" value="64"/>
    <default name="max_depth" value="32"/>
    <default name="seed" value="0"/>

    <integrator type="volpath">
        <integer name="max_depth" value="$max_depth"/>
        <integer name="rr_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, 1.7, 3.6" target="0, 0.45, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <medium type="homogeneous" id="grey">
        <!-- sigma_t = scale * sigma_t: RGB inputs must lie in [0, 1] in Mitsuba's spectral
             variants (they are upsampled as reflectance spectra), so the magnitude goes in scale. -->
        <rgb name="sigma_t" value="1"/>
        <rgb name="albedo" value="0.9"/>
        <float name="scale" value="2"/>
        <phase type="isotropic"/>
    </medium>

    <!-- Floor: 4 x 4 at y = 0, normal +y. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="2" y="2"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.5, 0.5"/>
        </bsdf>
    </shape>

    <!-- The medium cube: 1 x 1 x 1, turned 30 degrees, 0.01 above the floor. -->
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.5"/>
            <rotate y="1" angle="30"/>
            <translate y="0.51"/>
        </transform>
        <bsdf type="null"/>
        <ref name="interior" id="grey"/>
    </shape>

    <!-- Area light: 1 x 1, facing down, above and left of the cube. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.5" y="0.5"/>
            <rotate x="1" angle="90"/>
            <translate x="-0.6" y="2.4" z="0.3"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="9, 8.5, 7.5"/>
        </emitter>
    </shape>

    <emitter type="constant">
        <rgb name="radiance" value="0.12, 0.14, 0.18"/>
    </emitter>
</scene>
