<?xml version="1.0" encoding="utf-8"?>
<!-- A smooth BK7 dielectric sphere resting on a checkerboard floor, lit by an area light
     above and to the side plus a dim constant environment. Caustic + refraction test. -->
<scene version="3.0.0">
    <default name="res" value="256"/>
    <default name="spp" value="64"/>
    <default name="max_depth" value="12"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="$max_depth"/>
        <integer name="rr_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="38"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, 1.4, 3.6" target="0, -0.35, 0" up="0, 1, 0"/>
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

    <!-- Glass sphere, radius 0.6, touching the floor. -->
    <shape type="sphere">
        <point name="center" x="0" y="-0.4" z="0"/>
        <float name="radius" value="0.6"/>
        <bsdf type="dielectric">
            <string name="int_ior" value="bk7"/>
            <string name="ext_ior" value="air"/>
        </bsdf>
    </shape>

    <!-- Floor: 8 x 8 rectangle at y = -1 with a 12 x 12 checkerboard. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="4" y="4"/>
            <rotate x="1" angle="-90"/>
            <translate y="-1"/>
        </transform>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <texture type="checkerboard" name="reflectance">
                    <rgb name="color0" value="0.75, 0.75, 0.7"/>
                    <rgb name="color1" value="0.1, 0.15, 0.35"/>
                    <transform name="to_uv">
                        <scale x="6" y="6"/>
                    </transform>
                </texture>
            </bsdf>
        </bsdf>
    </shape>

    <!-- Area light 2 x 2, facing down, above and to the right (large, so the caustic is not too noisy). -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="1" y="1"/>
            <rotate x="1" angle="90"/>
            <translate x="1.2" y="2.5" z="-0.3"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="3.6, 3.6, 3.6"/>
        </emitter>
    </shape>

    <emitter type="constant">
        <rgb name="radiance" value="0.3, 0.35, 0.45"/>
    </emitter>
</scene>
