<?xml version="1.0" encoding="utf-8"?>
<!-- A chromatic homogeneous medium (RGB sigma_t (1, 3, 6), RGB albedo (0.95, 0.8, 0.6),
     isotropic) in a sphere with a null boundary, lit only by the synthetic HDR sky
     ../textures/sky_64x32.exr. Red light crosses it, blue is scattered near the surface.
     Loads unchanged in turbida and Mitsuba 3 (volpath). -->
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
            <lookat origin="0, 0.4, 3.4" target="0, 0, 0" up="0, 1, 0"/>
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

    <medium type="homogeneous" id="tinted">
        <!-- sigma_t = 6 * (1/6, 1/2, 1) = (1, 3, 6) per RGB channel (Mitsuba's spectral variants
             need RGB inputs in [0, 1]: they are upsampled as reflectance spectra). -->
        <rgb name="sigma_t" value="0.16666667, 0.5, 1"/>
        <rgb name="albedo" value="0.95, 0.8, 0.6"/>
        <float name="scale" value="6"/>
        <phase type="isotropic"/>
    </medium>

    <shape type="sphere">
        <point name="center" x="0" y="0" z="0"/>
        <float name="radius" value="0.9"/>
        <bsdf type="null"/>
        <ref name="interior" id="tinted"/>
    </shape>

    <emitter type="envmap">
        <string name="filename" value="../textures/sky_64x32.exr"/>
        <float name="scale" value="1"/>
    </emitter>
</scene>
