<?xml version="1.0" encoding="utf-8"?>
<!-- A procedural torus OBJ (meshes/torus.obj: 2304 triangles with vt and vn) in rough
     plastic on a diffuse floor, lit by a point light and an area light. -->
<scene version="3.0.0">
    <default name="res" value="256"/>
    <default name="spp" value="64"/>
    <default name="max_depth" value="8"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="$max_depth"/>
        <integer name="rr_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, 1.6, 3.2" target="0, -0.2, 0" up="0, 1, 0"/>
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

    <!-- Torus: major radius 0.6, minor 0.25 in the xz plane, tilted about x. -->
    <shape type="obj">
        <string name="filename" value="meshes/torus.obj"/>
        <transform name="to_world">
            <rotate x="1" angle="35"/>
            <rotate y="1" angle="20"/>
            <translate y="-0.25"/>
        </transform>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.15"/>
            <rgb name="diffuse_reflectance" value="0.1, 0.25, 0.7"/>
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>

    <!-- Floor: 6 x 6 at y = -1. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="3" y="3"/>
            <rotate x="1" angle="-90"/>
            <translate y="-1"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6, 0.55, 0.5"/>
        </bsdf>
    </shape>

    <emitter type="point">
        <point name="position" x="1.5" y="2.5" z="1.5"/>
        <rgb name="intensity" value="10, 9, 8"/>
    </emitter>

    <!-- Area light 1 x 1 on the left, tilted towards the torus. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.5" y="0.5"/>
            <rotate x="1" angle="90"/>
            <rotate z="1" angle="40"/>
            <translate x="-2" y="1.5" z="0.5"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="6, 7, 8"/>
        </emitter>
    </shape>
</scene>
