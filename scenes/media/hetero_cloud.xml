<?xml version="1.0" encoding="utf-8"?>
<!-- A cumulus-like heterogeneous cloud (cloud_64.vol, made by make_cloud.py: 64^3 density in
     [0, 1], sigma_t scale 20, albedo 0.99, Henyey-Greenstein g = 0.6) in a null-boundary cube,
     lit by a directional sun from behind-above (silver lining) and a blue constant sky.
     Loads unchanged in turbida and Mitsuba 3 (volpath). -->
<scene version="3.0.0">
    <default name="res" value="256"/>
    <default name="spp" value="64"/>
    <default name="max_depth" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="volpath">
        <integer name="max_depth" value="$max_depth"/>
        <integer name="rr_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="25"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, -0.3, 3.2" target="0, 0.03, 0" up="0, 1, 0"/>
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

    <!-- The grid's unit cube maps onto the container cube [-0.6, 0.6]^3. -->
    <medium type="heterogeneous" id="cloud">
        <volume name="sigma_t" type="gridvolume">
            <string name="filename" value="cloud_64.vol"/>
            <transform name="to_world">
                <scale value="1.2"/>
                <translate x="-0.6" y="-0.6" z="-0.6"/>
            </transform>
        </volume>
        <rgb name="albedo" value="0.99"/>
        <float name="scale" value="20"/>
        <phase type="hg">
            <float name="g" value="0.6"/>
        </phase>
    </medium>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.6"/>
        </transform>
        <bsdf type="null"/>
        <ref name="interior" id="cloud"/>
    </shape>

    <!-- Sun behind the cloud, above and to the right: propagation towards the camera and down
         (40 deg elevation, 60 deg right of straight behind). -->
    <emitter type="directional">
        <vector name="direction" x="-0.66341395" y="-0.64278761" z="0.38302222"/>
        <rgb name="irradiance" value="6.0, 5.7, 5.2"/>
    </emitter>

    <emitter type="constant">
        <rgb name="radiance" value="0.10, 0.17, 0.34"/>
    </emitter>
</scene>
