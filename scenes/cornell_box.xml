<?xml version="1.0" encoding="utf-8"?>
<!-- Cornell-box-like room: red/green/white diffuse walls (rectangles), a small area light
     just under the ceiling, two diffuse boxes. Loads unchanged in turbida and Mitsuba 3.
     Defaults: 256x256, 64 spp (tests override res/spp through defines / -D). -->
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
            <lookat origin="0, 0, 3.9" target="0, 0, 0" up="0, 1, 0"/>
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

    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.73, 0.73, 0.73"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <rgb name="reflectance" value="0.63, 0.065, 0.05"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <rgb name="reflectance" value="0.14, 0.45, 0.091"/>
    </bsdf>
    <bsdf type="diffuse" id="light_bsdf">
        <rgb name="reflectance" value="0.78"/>
    </bsdf>

    <!-- Room [-1, 1]^3, every wall's normal faces inwards. -->
    <shape type="rectangle">  <!-- floor, normal +y -->
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <translate y="-1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">  <!-- ceiling, normal -y -->
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate y="1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">  <!-- back wall, normal +z -->
        <transform name="to_world">
            <translate z="-1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">  <!-- left wall (red), normal +x -->
        <transform name="to_world">
            <rotate y="1" angle="90"/>
            <translate x="-1"/>
        </transform>
        <ref id="red"/>
    </shape>
    <shape type="rectangle">  <!-- right wall (green), normal -x -->
        <transform name="to_world">
            <rotate y="1" angle="-90"/>
            <translate x="1"/>
        </transform>
        <ref id="green"/>
    </shape>

    <!-- Area light: 0.5 x 0.5, facing down, just under the ceiling. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.25" y="0.25"/>
            <rotate x="1" angle="90"/>
            <translate y="0.98"/>
        </transform>
        <ref id="light_bsdf"/>
        <emitter type="area">
            <rgb name="radiance" value="17, 13, 9"/>
        </emitter>
    </shape>

    <!-- Tall box (back left) and short box (front right). -->
    <shape type="cube">
        <transform name="to_world">
            <scale x="0.3" y="0.6" z="0.3"/>
            <rotate y="1" angle="20"/>
            <translate x="-0.35" y="-0.4" z="-0.3"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale x="0.3" y="0.3" z="0.3"/>
            <rotate y="1" angle="-18"/>
            <translate x="0.38" y="-0.7" z="0.3"/>
        </transform>
        <ref id="white"/>
    </shape>
</scene>
