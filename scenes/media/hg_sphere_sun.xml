<?xml version="1.0" encoding="utf-8"?>
<!-- A forward-scattering sphere (homogeneous, sigma_t 3, albedo 0.95, Henyey-Greenstein
     g = 0.7) behind a null boundary, floating above a diffuse floor, back-lit by a directional
     sun (light travelling towards the camera and down) plus a dim constant sky. Loads unchanged
     in turbida and Mitsuba 3 (volpath). -->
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
        <float name="fov" value="42"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, 1.2, 4.0" target="0, 0.7, 0" up="0, 1, 0"/>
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

    <medium type="homogeneous" id="milk">
        <rgb name="sigma_t" value="1"/>
        <rgb name="albedo" value="0.95"/>
        <float name="scale" value="3"/>
        <phase type="hg">
            <float name="g" value="0.7"/>
        </phase>
    </medium>

    <shape type="sphere">
        <point name="center" x="0" y="0.9" z="0"/>
        <float name="radius" value="0.75"/>
        <bsdf type="null"/>
        <ref name="interior" id="milk"/>
    </shape>

    <!-- Floor: 8 x 8 at y = 0, normal +y. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="4" y="4"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.45, 0.42, 0.38"/>
        </bsdf>
    </shape>

    <!-- Sun: unit direction of propagation (from behind-left-above, 45 deg elevation). -->
    <emitter type="directional">
        <vector name="direction" x="0.4" y="-0.70710678" z="0.58309519"/>
        <rgb name="irradiance" value="3.2, 3.0, 2.7"/>
    </emitter>

    <emitter type="constant">
        <rgb name="radiance" value="0.06, 0.08, 0.12"/>
    </emitter>
</scene>
